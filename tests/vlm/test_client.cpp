// The chat-completions client against a real HTTP server on loopback: streaming and not, retries, deadlines,
// dropped connections and the errors a user must be able to act on.
#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <opencv2/core.hpp>

#include "vlm/cache.hpp"
#include "vlm/client.hpp"
// after Eigen (via vlm/cache.hpp): httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's headers
#include "fake_server.hpp"

namespace rekep::vlm {
namespace {

using testing::decode_base64;
using testing::FakeServer;

const char* const kKey = "sk-test-0123456789-secret";

ClientOptions options_for(const FakeServer& s, std::vector<double>* waits = nullptr) {
  ClientOptions o;
  o.base_url = s.base_url();
  o.api_key = kKey;
  o.model = "gpt-4o";
  o.deadline = 20.0;
  o.connect_timeout = 2.0;
  o.max_retries = 3;
  o.backoff_initial = 0.25;
  o.backoff_max = 2.0;
  o.wait = [waits](double s) {
    if (waits) waits->push_back(s);
  };
  return o;
}

cv::Mat test_image() {
  cv::Mat rgb(6, 8, CV_8UC3);
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(30 * x, 40 * y, 200);
  return rgb;
}

std::vector<ChatMessage> query(const std::vector<std::uint8_t>& png) {
  return {{"user", "Query Task: \"(single-arm) put the pen in the holder\"", png}};
}

TEST(Base64, Rfc4648Vectors) {
  auto enc = [](const std::string& s) { return base64_encode(std::vector<std::uint8_t>(s.begin(), s.end())); };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foob"), "Zm9vYg==");
  EXPECT_EQ(enc("fooba"), "Zm9vYmE=");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
  std::vector<std::uint8_t> all(1000);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint8_t>(i * 7);
  EXPECT_EQ(decode_base64(base64_encode(all)), all);  // no line breaks, any length
}

// The request the server saw: model, sampling settings, the key, the prompt and the image.
void expect_request(const testing::Seen& s, const std::vector<std::uint8_t>& png, bool stream) {
  ASSERT_TRUE(s.body.is_object());
  EXPECT_EQ(s.body["model"], "gpt-4o");
  EXPECT_EQ(s.body["temperature"], 0.0);
  EXPECT_EQ(s.body["max_tokens"], 2048);
  EXPECT_EQ(s.body["stream"], stream);
  EXPECT_EQ(s.authorization, std::string("Bearer ") + kKey);
  const auto& msgs = s.body["messages"];
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0]["role"], "user");
  const auto& parts = msgs[0]["content"];
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0]["type"], "text");
  EXPECT_NE(parts[0]["text"].get<std::string>().find("put the pen in the holder"), std::string::npos);
  EXPECT_EQ(parts[1]["type"], "image_url");
  const std::string url = parts[1]["image_url"]["url"];
  const std::string prefix = "data:image/png;base64,";
  ASSERT_EQ(url.rfind(prefix, 0), 0u) << url.substr(0, 40);
  EXPECT_EQ(decode_base64(url.substr(prefix.size())), png);
}

TEST(ChatClient, GoodAnswerNotStreamed) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json("num_stages = 1"), "application/json");
  });
  ClientOptions o = options_for(server);
  o.stream = false;
  const std::vector<std::uint8_t> png = encode_png(test_image());
  const ChatResult r = ChatClient(o).complete(query(png));
  EXPECT_EQ(r.content, "num_stages = 1");
  EXPECT_EQ(r.finish_reason, "stop");
  EXPECT_EQ(r.model, "gpt-4o");
  EXPECT_EQ(r.attempts, 1);
  ASSERT_EQ(server.seen().size(), 1u);
  expect_request(server.seen()[0], png, false);
}

TEST(ChatClient, GoodAnswerStreamedWithProgress) {
  std::string answer;
  for (int i = 0; i < 50; ++i) answer += "line " + std::to_string(i) + " ünïcode ✓\n";
  FakeServer server([&](int, const httplib::Request&, httplib::Response& res) {
    testing::stream_events(res, testing::completion_events(answer, 5), -1, 3);
  });
  ClientOptions o = options_for(server);
  int calls = 0, done = 0;
  std::size_t last_chars = 0;
  o.progress = [&](double, std::size_t chars, bool d) {
    ++calls;
    done += d;
    last_chars = chars;
  };
  const std::vector<std::uint8_t> png = encode_png(test_image());
  const ChatResult r = ChatClient(o).complete(query(png));
  EXPECT_EQ(r.content, answer);  // writes split inside lines and UTF-8 characters reassemble
  EXPECT_EQ(r.finish_reason, "stop");
  EXPECT_GE(calls, 1);
  EXPECT_EQ(done, 1);
  EXPECT_EQ(last_chars, answer.size());
  ASSERT_EQ(server.seen().size(), 1u);
  expect_request(server.seen()[0], png, true);
}

TEST(ChatClient, ServerIgnoringStreamFlagStillWorks) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json("plain"), "application/json");
  });
  EXPECT_EQ(ChatClient(options_for(server)).complete(query({})).content, "plain");
}

TEST(ChatClient, RateLimitedHonoursRetryAfter) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    if (n == 0) {
      res.status = 429;
      res.set_header("Retry-After", "1");
      res.set_content(testing::error_json("Rate limit reached for gpt-4o", "rate_limit_exceeded"), "application/json");
    } else {
      testing::stream_events(res, testing::completion_events("after the wait"));
    }
  });
  std::vector<double> waits;
  const ChatResult r = ChatClient(options_for(server, &waits)).complete(query({}));
  EXPECT_EQ(r.content, "after the wait");
  EXPECT_EQ(r.attempts, 2);
  EXPECT_EQ(waits, std::vector<double>{1.0});  // the server's 1 s, not the 0.25 s backoff
  ASSERT_EQ(r.retry_log.size(), 1u);
  EXPECT_NE(r.retry_log[0].find("429"), std::string::npos) << r.retry_log[0];
  EXPECT_NE(r.retry_log[0].find("Rate limit reached"), std::string::npos) << r.retry_log[0];
}

TEST(ChatClient, RetryAfterMillisecondsAndDates) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    if (n == 0) {
      res.status = 429;
      res.set_header("retry-after-ms", "1500");
      res.set_header("Retry-After", "2");
    } else if (n == 1) {
      res.status = 503;
      res.set_header("Retry-After", "Wed, 21 Oct 2015 07:28:00 GMT");  // in the past: retry at once
    } else {
      res.set_content(testing::completion_json("ok"), "application/json");
    }
  });
  std::vector<double> waits;
  EXPECT_EQ(ChatClient(options_for(server, &waits)).complete(query({})).content, "ok");
  EXPECT_EQ(waits, (std::vector<double>{1.5, 0.0}));
}

TEST(ChatClient, ServerErrorBacksOffExponentially) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    if (n < 3) {
      res.status = n == 0 ? 500 : 502;
      res.set_content("upstream failure", "text/plain");
    } else {
      testing::stream_events(res, testing::completion_events("fourth time lucky"));
    }
  });
  std::vector<double> waits;
  const ChatResult r = ChatClient(options_for(server, &waits)).complete(query({}));
  EXPECT_EQ(r.content, "fourth time lucky");
  EXPECT_EQ(r.attempts, 4);
  EXPECT_EQ(waits, (std::vector<double>{0.25, 0.5, 1.0}));
}

TEST(ChatClient, GivesUpAfterMaxRetries) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.status = 503;
    res.set_content(testing::error_json("The server is overloaded", "overloaded"), "application/json");
  });
  ClientOptions o = options_for(server);
  o.max_retries = 2;
  try {
    ChatClient(o).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::server);
    EXPECT_NE(std::string(e.what()).find("503"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("overloaded"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 attempts"), std::string::npos) << e.what();
  }
  EXPECT_EQ(server.seen().size(), 3u);
}

TEST(ChatClient, StalledServerHitsTheDeadline) {
  FakeServer* self = nullptr;
  FakeServer server([&](int, const httplib::Request&, httplib::Response& res) {
    self->stall(std::chrono::seconds(20));
    res.set_content(testing::completion_json("too late"), "application/json");
  });
  self = &server;
  ClientOptions o = options_for(server);
  o.deadline = 0.8;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    ChatClient(o).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::deadline) << e.what();
    EXPECT_NE(std::string(e.what()).find("deadline"), std::string::npos) << e.what();
  }
  // The deadline is enforced: the call returned long before the server's 20 s stall ended.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

TEST(ChatClient, StallMidStreamHitsTheDeadline) {
  FakeServer* self = nullptr;
  FakeServer server([&](int, const httplib::Request&, httplib::Response& res) {
    res.set_chunked_content_provider("text/event-stream", [&](std::size_t, httplib::DataSink& sink) {
      const std::string first = testing::completion_events("partial answer")[2];
      sink.write(first.data(), first.size());
      self->stall(std::chrono::seconds(20));
      return false;
    });
  });
  self = &server;
  ClientOptions o = options_for(server);
  o.deadline = 0.8;
  try {
    ChatClient(o).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::deadline) << e.what();
    EXPECT_NE(std::string(e.what()).find("chars"), std::string::npos) << e.what();
  }
}

TEST(ChatClient, DroppedConnectionMidStreamIsRetried) {
  const std::string full = "a complete answer that is long enough to be cut in the middle";
  FakeServer server([&](int n, const httplib::Request&, httplib::Response& res) {
    testing::stream_events(res, testing::completion_events(full, 4), n == 0 ? 5 : -1);
  });
  std::vector<double> waits;
  const ChatResult r = ChatClient(options_for(server, &waits)).complete(query({}));
  EXPECT_EQ(r.content, full);  // the second attempt's answer alone, not glued to the cut one
  EXPECT_EQ(r.attempts, 2);
  EXPECT_EQ(waits.size(), 1u);
  ASSERT_EQ(r.retry_log.size(), 1u);
}

TEST(ChatClient, StreamEndingWithoutDoneIsADrop) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    std::vector<std::string> ev = testing::completion_events("cut short");
    if (n == 0) ev.resize(3);  // no finish_reason, no [DONE], but a clean end of the body
    testing::stream_events(res, ev);
  });
  const ChatResult r = ChatClient(options_for(server)).complete(query({}));
  EXPECT_EQ(r.content, "cut short");
  EXPECT_EQ(r.attempts, 2);
}

TEST(ChatClient, RefusedConnectionIsRetriedThenReported) {
  int port;
  {
    FakeServer gone([](int, const httplib::Request&, httplib::Response&) {});
    port = gone.port();
  }  // nothing listens there any more
  ClientOptions o;
  o.base_url = "http://127.0.0.1:" + std::to_string(port) + "/v1";
  o.api_key = kKey;
  o.max_retries = 1;
  std::vector<double> waits;
  o.wait = [&](double s) { waits.push_back(s); };
  try {
    ChatClient(o).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::network);
    EXPECT_NE(std::string(e.what()).find(std::to_string(port)), std::string::npos) << e.what();
  }
  EXPECT_EQ(waits.size(), 1u);
}

TEST(ChatClient, UnauthorizedIsNotRetriedAndNeverShowsTheKey) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.status = 401;
    res.set_content(testing::error_json("Incorrect API key provided.", "invalid_api_key"), "application/json");
  });
  try {
    ChatClient(options_for(server)).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::auth);
    EXPECT_NE(what.find("401"), std::string::npos) << what;
    EXPECT_NE(what.find("Incorrect API key provided."), std::string::npos) << what;
    EXPECT_NE(what.find("OPENAI_API_KEY"), std::string::npos) << what;
    EXPECT_EQ(what.find(kKey), std::string::npos) << what;
    EXPECT_EQ(what.find("0123456789"), std::string::npos) << what;
  }
  EXPECT_EQ(server.seen().size(), 1u);
}

TEST(ChatClient, UnknownModelNamesIt) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.status = 404;
    res.set_content(testing::error_json("The model `gpt-5o` does not exist", "model_not_found"), "application/json");
  });
  ClientOptions o = options_for(server);
  o.model = "gpt-5o";
  try {
    ChatClient(o).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::not_found);
    EXPECT_NE(std::string(e.what()).find("'gpt-5o'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_EQ(server.seen().size(), 1u);
}

TEST(ChatClient, MalformedJsonIsReported) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    if (n == 0) res.set_content("{\"choices\": [{\"message\": ", "application/json");
    if (n == 1) res.set_content("{\"object\": \"chat.completion\"}", "application/json");
  });
  ClientOptions o = options_for(server);
  o.stream = false;
  for (const char* expected : {"not JSON", "no choices[0].message"}) {
    try {
      ChatClient(o).complete(query({}));
      FAIL() << "no error";
    } catch (const VlmError& e) {
      EXPECT_EQ(e.kind(), ErrorKind::malformed);
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(server.seen().size(), 2u);  // not retried
}

TEST(ChatClient, MalformedStreamEventIsReported) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    testing::stream_events(
        res, {"data: {\"choices\": [{\"delta\": {\"content\": \"a\"}}]}\n\n", "data: {oops\n\n", "data: [DONE]\n\n"});
  });
  try {
    ChatClient(options_for(server)).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::malformed);
    EXPECT_NE(std::string(e.what()).find("{oops"), std::string::npos) << e.what();
  }
}

TEST(ChatClient, EmptyAnswerIsAnError) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    if (n == 0)
      testing::stream_events(res, testing::completion_events(""));
    else
      res.set_content(testing::completion_json("  \n"), "application/json");
  });
  for (int i = 0; i < 2; ++i) {
    try {
      ChatClient(options_for(server)).complete(query({}));
      FAIL() << "no error";
    } catch (const VlmError& e) {
      EXPECT_EQ(e.kind(), ErrorKind::empty);
      EXPECT_NE(std::string(e.what()).find("empty answer"), std::string::npos) << e.what();
    }
  }
}

// A server that streams without end: 64 KB deltas (answer text) or keep-alive comments (no text, only bytes). The
// client reads one attempt up to the bound for max_tokens and stops with too_long; no retry, no deadline wait.
void endless_stream(httplib::Response& res, bool text) {
  res.set_chunked_content_provider("text/event-stream", [text](std::size_t, httplib::DataSink& sink) {
    const std::string event = text ? testing::completion_events(std::string(64 << 10, 'x'), 64 << 10)[2]
                                   : std::string(": keep-alive " + std::string(1000, '.') + "\n\n");
    for (int i = 0; i < 100000; ++i)  // 6 GB of text, 100 MB of comments: far past any bound
      if (!sink.write(event.data(), event.size())) return false;
    sink.done();
    return true;
  });
}

TEST(ChatClient, EndlessStreamStopsAtTheBoundAndIsNotRetried) {
  for (bool text : {true, false}) {
    FakeServer server([text](int, const httplib::Request&, httplib::Response& res) { endless_stream(res, text); });
    ClientOptions o = options_for(server);
    o.max_tokens = 2048;
    const auto [content_bound, wire_bound] = answer_bound(o);
    EXPECT_EQ(content_bound, 32u * 2048u);  // 32 bytes a token, under the 1 MiB answer limit
    std::size_t chars_seen = 0;
    o.progress = [&](double, std::size_t chars, bool) { chars_seen = std::max(chars_seen, chars); };
    try {
      ChatClient(o).complete(query({}));
      FAIL() << "no error";
    } catch (const VlmError& e) {
      EXPECT_EQ(e.kind(), ErrorKind::too_long) << e.what();
      const std::string what = e.what();
      EXPECT_NE(what.find("too long for max_tokens 2048"), std::string::npos) << what;
      EXPECT_NE(what.find(text ? "bytes of answer text" : "bytes received"), std::string::npos) << what;
      EXPECT_NE(what.find("not retried"), std::string::npos) << what;
    }
    EXPECT_EQ(server.seen().size(), 1u);                 // one attempt
    EXPECT_LE(chars_seen, content_bound + (64u << 10));  // stopped within one delta of the bound
  }
}

TEST(ChatClient, OversizedWholeAnswerIsTooLong) {
  // Not streamed: 100 KB of text for max_tokens 1024 (bound 32 KiB); at 1 MiB the answer limit itself holds.
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(std::string(100000, 'y')), "application/json");
  });
  ClientOptions o = options_for(server);
  o.stream = false;
  o.max_tokens = 1024;
  try {
    ChatClient(o).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::too_long) << e.what();
    EXPECT_NE(std::string(e.what()).find("100000 bytes of answer text, past the bound of 32768"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(server.seen().size(), 1u);
  o.max_tokens = 1 << 20;  // a huge token budget: the answer limit (1 MiB) bounds the text
  EXPECT_EQ(answer_bound(o).first, std::size_t{1} << 20);
  EXPECT_EQ(ChatClient(o).complete(query({})).content.size(), 100000u);
}

TEST(ChatClient, RetryAfterPastTheDeadlineFailsAtOnce) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.status = 429;
    res.set_header("Retry-After", "3600");
  });
  std::vector<double> waits;
  try {
    ChatClient(options_for(server, &waits)).complete(query({}));
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::deadline);
    EXPECT_NE(std::string(e.what()).find("429"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(waits.empty());
}

TEST(ChatClient, TextOnlyMessagesAreSentAsStrings) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json("ok"), "application/json");
  });
  ChatClient(options_for(server)).complete({{"user", "hello", {}}, {"assistant", "hi", {}}, {"user", "again", {}}});
  const nlohmann::json msgs = server.seen().at(0).body["messages"];
  ASSERT_EQ(msgs.size(), 3u);
  EXPECT_EQ(msgs[1]["role"], "assistant");
  EXPECT_EQ(msgs[2]["content"], "again");
}

}  // namespace
}  // namespace rekep::vlm

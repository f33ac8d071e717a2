// Settings of constraint generation: the reference's `constraint_generator` section of config.yaml plus the
// client's connection knobs (the reference leaves those to the openai package's defaults).
#pragma once

#include <string>

#include "config/fields.hpp"

namespace rekep::vlm {

// Which prompt family: the reference code's (grasp/release keypoint lists and the grasp helper; single-arm and our
// bimanual extension of it) or the paper's appendix A.6 text (one prompt for both arm counts, no grasp lists).
enum class PromptStyle { reference, paper };

struct GeneratorConfig {
  std::string base_url = "https://api.openai.com/v1";  // chat-completions root; OPENAI_BASE_URL overrides it
  std::string model = "gpt-4o";  // the reference uses chatgpt-4o-latest; the issue asks for gpt-4o
  double temperature = 0.0;
  int max_tokens = 2048;
  bool stream = true;     // server-sent events, progress on stderr
  int repair_rounds = 2;  // follow-up messages quoting the errors of an invalid answer
  PromptStyle prompt_style = PromptStyle::reference;
  std::string prompt_template;    // path of a user template with {instruction}; empty = built-in by style/arms
  double connect_timeout = 10.0;  // s, TCP + TLS connect of one attempt
  double deadline = 300.0;        // s, whole query (all attempts and waits) of one round
  int max_retries = 4;            // extra attempts on 429, 5xx, dropped or refused connections
  double backoff_initial = 1.0;   // s, wait before the first retry; doubles each retry
  double backoff_max = 30.0;      // s, longest wait between attempts (a longer Retry-After is honoured
                                  // as long as it fits the deadline)

  template <class V>
  void visit(V& v) {
    v("base_url", base_url, "chat-completions root URL (OPENAI_BASE_URL overrides)");
    v("model", model, "model name sent to the server");
    v("temperature", temperature, "sampling temperature", config::between(0, 2));
    v("max_tokens", max_tokens, "longest answer, tokens", config::at_least(1));
    v("stream", stream, "stream the answer (server-sent events)");
    v("repair_rounds", repair_rounds, "follow-up rounds quoting the errors of an invalid answer", config::non_negative);
    v("prompt_style", prompt_style, "built-in prompt family",
      config::Choices<PromptStyle>{{PromptStyle::reference, "reference"}, {PromptStyle::paper, "paper"}});
    v("prompt_template", prompt_template, "path of a prompt template with {instruction}; empty = built-in");
    v("connect_timeout", connect_timeout, "s, connect timeout of one attempt", config::positive);
    v("deadline", deadline, "s, overall deadline of one query, retries included", config::positive);
    v("max_retries", max_retries, "extra attempts on 429/5xx/dropped connections", config::non_negative);
    v("backoff_initial", backoff_initial, "s, first retry wait (doubles each retry)", config::non_negative);
    v("backoff_max", backoff_max, "s, longest computed retry wait", config::non_negative);
  }
};

}  // namespace rekep::vlm

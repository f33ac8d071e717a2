#include "vlm/generator.hpp"

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "vlm/cache.hpp"
#include "vlm/prompt.hpp"

namespace rekep::vlm {
namespace {

// query.json: what was asked, of whom, and every round.
struct QueryLog {
  nlohmann::ordered_json j;

  QueryLog(const GeneratorConfig& config, const ClientOptions& client, const Query& q) {
    j["instruction"] = q.instruction;
    j["num_arms"] = q.num_arms;
    j["base_url"] = client.base_url;
    j["model"] = client.model;
    j["temperature"] = client.temperature;
    j["max_tokens"] = client.max_tokens;
    j["prompt_template"] =
        config.prompt_template.empty()
            ? std::string(config.prompt_style == PromptStyle::paper ? "builtin:paper" : "builtin:reference")
            : config.prompt_template;
    j["valid"] = false;
    j["rounds"] = nlohmann::ordered_json::array();
  }
  void add(const Round& r, int index, const ChatResult& result) {
    nlohmann::ordered_json e;
    e["request_file"] = index == 0 ? "prompt.txt" : "round" + std::to_string(index) + "_request.txt";
    e["output_file"] = "round" + std::to_string(index) + "_output_raw.txt";
    e["errors"] = r.errors;
    e["attempts"] = r.attempts;
    e["seconds"] = r.seconds;
    e["finish_reason"] = r.finish_reason;
    e["server_model"] = result.model;
    e["retries"] = result.retry_log;
    j["rounds"].push_back(e);
  }
  void save(const std::filesystem::path& folder) const { write_text(folder / "query.json", j.dump(2) + "\n"); }
};

// A reused folder must not keep the program of an earlier query.
void remove_stale_files(const std::filesystem::path& folder) {
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    const bool ours = name == "metadata.json" || name == "output_raw.txt" || name == "query.json" ||
                      name.rfind("round", 0) == 0 ||
                      (name.size() > 16 && name.compare(name.size() - 16, 16, "_constraints.txt") == 0);
    if (ours && e.is_regular_file()) std::filesystem::remove(e.path());
  }
}

}  // namespace

ConstraintGenerator::ConstraintGenerator(GeneratorConfig config, ChatClient client, Validator validate)
    : config_(std::move(config)), client_(std::move(client)), validate_(std::move(validate)) {
  if (!validate_) throw std::invalid_argument("ConstraintGenerator: no validator given");
  if (config_.repair_rounds < 0)
    throw std::invalid_argument("constraint_generator.repair_rounds must be >= 0, got " +
                                std::to_string(config_.repair_rounds));
}

Generation ConstraintGenerator::generate(const Query& q, const std::filesystem::path& folder) const {
  if (q.keypoints.rows() < 1) throw std::invalid_argument("query: no keypoints given");
  const std::vector<std::uint8_t> png = encode_png(q.overlay);  // checks the image
  Generation g;
  g.prompt = build_prompt(load_template(config_, q.num_arms), q.instruction, q.num_arms);  // checks the rest
  g.folder = folder;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw std::runtime_error("cannot create the query folder '" + folder.string() + "': " + ec.message());
  remove_stale_files(folder);
  write_text(folder / "query_img.png", std::string(png.begin(), png.end()));
  write_text(folder / "prompt.txt", g.prompt);

  QueryLog log(config_, client_.options(), q);
  std::vector<ChatMessage> messages{{"user", g.prompt, png}};
  for (int round = 0; round <= config_.repair_rounds; ++round) {
    ChatResult result;
    try {
      result = client_.complete(messages);
    } catch (const VlmError& e) {
      log.j["error"] = e.what();
      log.save(folder);
      throw;
    }
    Round r;
    r.request = messages.back().text;
    r.answer = result.content;
    r.attempts = result.attempts;
    r.seconds = result.seconds;
    r.finish_reason = result.finish_reason;
    r.errors = validate_(r.answer);
    if (r.errors.empty()) {  // the reference's loader also needs these lines
      try {
        parse_answer_metadata(r.answer);
      } catch (const std::runtime_error& e) {
        r.errors.push_back(std::string("module level: ") + e.what());
      }
    }
    write_text(folder / ("round" + std::to_string(round) + "_output_raw.txt"), r.answer);
    log.add(r, round, result);
    g.answer = r.answer;
    g.valid = r.errors.empty();
    g.rounds.push_back(r);
    if (g.valid || round == config_.repair_rounds) break;
    const std::string repair = repair_message(r.errors);
    write_text(folder / ("round" + std::to_string(round + 1) + "_request.txt"), repair);
    messages.push_back({"assistant", r.answer, {}});
    messages.push_back({"user", repair, {}});
  }
  write_text(folder / "output_raw.txt", g.answer);
  if (g.valid) write_program_files(folder, g.answer, q.keypoints);
  log.j["valid"] = g.valid;
  log.save(folder);
  return g;
}

ClientOptions client_options(const GeneratorConfig& config) {
  ClientOptions o;
  const char* key = std::getenv("OPENAI_API_KEY");
  if (!key || !*key)
    throw VlmError(ErrorKind::auth,
                   "OPENAI_API_KEY is unset: export your API key (for a local server without authentication, any "
                   "non-empty value)");
  o.api_key = key;
  const char* base = std::getenv("OPENAI_BASE_URL");
  o.base_url = base && *base ? base : config.base_url;
  o.model = config.model;
  o.temperature = config.temperature;
  o.max_tokens = config.max_tokens;
  o.stream = config.stream;
  o.connect_timeout = config.connect_timeout;
  o.deadline = config.deadline;
  o.max_retries = config.max_retries;
  o.backoff_initial = config.backoff_initial;
  o.backoff_max = config.backoff_max;
  return o;
}

}  // namespace rekep::vlm

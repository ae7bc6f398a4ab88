// Fuzz target: the experiment server's request decoders, tava::server::Api::handle (libs/server/src/api.cpp),
// over the real Service and a fresh SQLite store per input (a file on /dev/shm). Api::handle never throws: every error
// is a response, so only sanitizer reports, leaks, hangs and an escaping exception are bugs. Also checked: every
// response body is JSON (or a CSV/HTML download with status 200) and its status is one the API documents.
//
// An input is a sequence of requests separated by a line "---". A request is "METHOD /path?k=v&k2=v2", then
// optional header lines "Authorization: ..." / "Content-Type: ..." (default application/json) and then, after an
// empty line, the body. "$ADMIN" is replaced by the admin token, "$AGENT_KEY" by the agent key, "$CODE" by the last
// pilot link's code, "$TOKEN" / "$ID" by the last "token" / "id", "participant" or "agent_id" of a JSON response,
// so that the seeds
// (corpus/server_api/) walk a participant through the study and an agent through the agent API.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tava/server/api.hpp"
#include "tava/server/service.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"

namespace {

void replace_all(std::string& s, std::string_view from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
}

tava::server::Request decode(std::string text, const std::string& token, const std::string& id,
                             const std::string& code) {
  replace_all(text, "$ADMIN", "fuzz-admin-token-0123456789abcdef");
  replace_all(text, "$AGENT_KEY", "fuzz-agent-key-0123456789");
  replace_all(text, "$TOKEN", token);
  replace_all(text, "$ID", id);
  replace_all(text, "$CODE", code);
  tava::server::Request r;
  std::size_t line_end = text.find('\n');
  const std::string first = text.substr(0, line_end);
  const std::size_t space = first.find(' ');
  r.method = first.substr(0, space);
  std::string target = space == std::string::npos ? "" : first.substr(space + 1);
  if (const std::size_t q = target.find('?'); q != std::string::npos) {
    std::string query = target.substr(q + 1);
    target.resize(q);
    std::size_t start = 0;
    while (start <= query.size()) {
      std::size_t amp = query.find('&', start);
      const std::string kv = query.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
      const std::size_t eq = kv.find('=');
      r.query[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
      if (amp == std::string::npos) break;
      start = amp + 1;
    }
  }
  r.path = target;
  while (line_end != std::string::npos) {
    const std::size_t next = text.find('\n', line_end + 1);
    const std::string line =
        text.substr(line_end + 1, next == std::string::npos ? std::string::npos : next - line_end - 1);
    line_end = next;
    if (line.empty()) break;
    if (line.rfind("Authorization: ", 0) == 0) r.authorization = line.substr(15);
    if (line.rfind("Content-Type: ", 0) == 0) r.content_type = line.substr(14);
  }
  if (r.content_type.empty()) r.content_type = "application/json";  // unless a seed says otherwise
  if (line_end != std::string::npos) r.body = text.substr(line_end + 1);
  return r;
}

[[noreturn]] void fail(const std::string& what, const tava::server::Request& q, const tava::server::Response& r) {
  std::fprintf(stderr, "%s\nrequest: %s %s\nbody: %s\nresponse %d (%s): %s\n", what.c_str(), q.method.c_str(),
               q.path.c_str(), q.body.c_str(), r.status, r.content_type.c_str(), r.body.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tava::study::Study study = [] {
    tava::study::Study s = tava::study::preset("exp2");
    s.sites = 3;  // short missions: the seeds reach the questionnaire and the end in a few requests
    return s;
  }();
  if (size > 8192) return 0;
  // A fresh database per input (the store needs a file: WAL), on tmpfs when there is one.
  static const std::string path = [] {
    const char* dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::getenv("TMPDIR");
    return std::string(dir ? dir : "/tmp") + "/tava-fuzz-server-" + std::to_string(::getpid()) + ".db";
  }();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  auto store = tava::store::open_sqlite_store(path);
  tava::server::ServiceOptions options;
  options.admin_token = "fuzz-admin-token-0123456789abcdef";
  options.agent_keys = {"fuzz-agent-key-0123456789"};
  tava::server::Studies studies(*store, options);
  studies.add(study);
  const tava::server::Api api(studies);

  static const std::set<int> documented{200, 201, 400, 401, 403, 404, 405, 409, 415, 422, 429, 500, 503};
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string token, id, code;
  std::size_t start = 0;
  for (int n = 0; n < 64 && start <= input.size(); ++n) {
    std::size_t sep = input.find("\n---\n", start);
    const std::string text = input.substr(start, sep == std::string::npos ? std::string::npos : sep - start);
    start = sep == std::string::npos ? input.size() + 1 : sep + 5;
    const tava::server::Request q = decode(text, token, id, code);
    const tava::server::Response r = api.handle(q);
    if (!documented.count(r.status)) fail("undocumented status " + std::to_string(r.status), q, r);
    if (r.status == 500) fail("internal error (a bug, by api.hpp's contract)", q, r);
    if (r.content_type != "application/json") continue;  // CSV / HTML downloads
    const auto doc = nlohmann::json::parse(r.body, nullptr, false);
    if (doc.is_discarded()) fail("response body is not JSON", q, r);
    if (doc.is_object()) {
      if (doc.contains("token") && doc["token"].is_string()) token = doc["token"];
      if (doc.contains("code") && doc["code"].is_string() && doc.contains("link")) code = doc["code"];  // a pilot link
      for (const char* key : {"id", "participant", "agent_id"}) {
        if (doc.contains(key) && doc[key].is_string()) id = doc[key];
      }
    }
  }
  return 0;
}

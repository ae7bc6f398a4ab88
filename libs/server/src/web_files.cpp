#include "web_files.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace tava::server {

namespace fs = std::filesystem;

namespace {

std::string content_type(const fs::path& path) {
  static const std::map<std::string, std::string> types{{".html", "text/html; charset=utf-8"},
                                                        {".js", "text/javascript; charset=utf-8"},
                                                        {".css", "text/css; charset=utf-8"},
                                                        {".json", "application/json"},
                                                        {".svg", "image/svg+xml"},
                                                        {".png", "image/png"},
                                                        {".jpg", "image/jpeg"},
                                                        {".gif", "image/gif"},
                                                        {".ico", "image/x-icon"},
                                                        {".woff", "font/woff"},
                                                        {".woff2", "font/woff2"},
                                                        {".ttf", "font/ttf"},
                                                        {".mp3", "audio/mpeg"},
                                                        {".wav", "audio/wav"},
                                                        {".webp", "image/webp"}};
  const auto it = types.find(path.extension().string());
  return it == types.end() ? "" : it->second;
}

// The folders of the web root that the pages load files from (/static/<folder>/…); nothing else is served
// (not the README, not the build tools).
const std::set<std::string>& page_folders() {
  static const std::set<std::string> folders{"participant", "admin", "common", "vendor"};
  return folders;
}

// The page a participant sees for a study link this server does not run (it names no study: the link's text
// is not echoed into HTML).
Response unknown_study_page() {
  Response r;
  r.status = 404;
  r.content_type = "text/html; charset=utf-8";
  r.body =
      "<!doctype html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><meta name=\"viewport\" "
      "content=\"width=device-width, initial-scale=1\"><title>Study not found</title>"
      "<link rel=\"stylesheet\" href=\"/static/participant/style.css\"></head>\n<body><main class=\"notice\">"
      "<h1>This study link does not work</h1><p>There is no study under this link on this server. Please check "
      "the link you were given (copy it again from the recruitment site), or contact the researchers.</p>"
      "</main></body>\n</html>\n";
  return r;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& security_headers() {
  static const std::vector<std::pair<std::string, std::string>> headers{
      {"Content-Security-Policy",
       "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data:; "
       "connect-src 'self'; font-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; "
       "frame-ancestors 'none'"},
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "no-referrer"},
      {"X-Frame-Options", "DENY"},
      {"Cross-Origin-Opener-Policy", "same-origin"},
      {"Cross-Origin-Resource-Policy", "same-origin"},
      {"Permissions-Policy", "camera=(), microphone=(), geolocation=()"},
  };
  return headers;
}

Response text_response(int status, const std::string& text) {
  Response r;
  r.status = status;
  r.content_type = "text/plain; charset=utf-8";
  r.body = text + "\n";
  return r;
}

Response web_file(const fs::path& root, const std::string& relative) {
  const auto missing = [&] { return text_response(404, "not found: " + brief(relative, 200)); };
  if (relative.find('\0') != std::string::npos || relative.find('\\') != std::string::npos) return missing();
  const fs::path rel = fs::path(relative).lexically_normal();
  if (rel.is_absolute() || rel.empty() || !page_folders().count(rel.begin()->string())) return missing();
  for (const auto& part : rel) {
    if (part.string().empty() || part.string()[0] == '.') return missing();
  }
  std::error_code ec;
  const fs::path full = fs::weakly_canonical(root / rel, ec);
  const std::string prefix = root.string() + "/";
  const std::string type = content_type(full);
  if (ec || type.empty() || full.string().rfind(prefix, 0) != 0 || !fs::is_regular_file(full, ec)) return missing();
  std::ifstream in(full, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  Response r;
  r.content_type = type;
  r.body = text.str();
  r.headers["Cache-Control"] = "no-cache";
  return r;
}

Response page_response(const Request& r, const fs::path& root, const std::vector<std::string>& studies,
                       const Api& api) {
  if (r.method != "GET" && r.method != "HEAD") return Api::status_response(405);
  if (r.path == "/") {
    Response out;
    out.status = 302;
    out.content_type = "text/plain; charset=utf-8";
    out.headers["Location"] = "/s/" + (studies.empty() ? std::string() : studies.front());
    return out;
  }
  if (r.path.rfind("/s/", 0) == 0) {
    std::string link = r.path.substr(3);
    if (!link.empty() && link.back() == '/') link.pop_back();
    if (link.empty() || link.find('/') != std::string::npos) return text_response(404, "not found");
    if (std::find(studies.begin(), studies.end(), link) == studies.end()) return unknown_study_page();
    return web_file(root, "participant/index.html");
  }
  if (r.path == "/admin" || r.path == "/admin/") {
    if (r.query.count("login")) return api.admin_link(r);
    return web_file(root, "admin/index.html");
  }
  if (r.path.rfind("/static/", 0) == 0) return web_file(root, r.path.substr(8));
  return Api::status_response(404);
}

}  // namespace tava::server

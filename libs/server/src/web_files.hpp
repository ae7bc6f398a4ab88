// The pages of web/ as the server serves them (no HTTP library here): the files of the page folders under the web
// root, the headers of every response, and the routes that are neither /api/ nor the admin event stream.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "tava/server/api.hpp"

namespace tava::server {

// Headers on every response (CSP with frame-ancestors, nosniff, no referrer so the admin link's ?token= never
// leaves in a Referer header, no framing).
const std::vector<std::pair<std::string, std::string>>& security_headers();

Response text_response(int status, const std::string& text);

// A file under the web root, in one of the page folders (participant, admin, common, vendor); nothing outside
// them (after resolving "..", symlinks), nothing of a type the server does not know: 404.
Response web_file(const std::filesystem::path& root, const std::string& relative);

// A request that is neither /api/ nor the event stream: / (to the study link), /s/<study> (the participant page;
// another study: a page that says the link does not work), /admin (the admin page; ?token= is the admin link),
// /static/<folder>/<file>; other methods than GET and HEAD: 405.
Response page_response(const Request& request, const std::filesystem::path& root,
                       const std::vector<std::string>& studies, const Api& api);

}  // namespace tava::server

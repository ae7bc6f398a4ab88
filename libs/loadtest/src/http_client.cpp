// The load tester's transport: the client side (cpp-httplib), the only file that includes it.
#include "tava/loadtest/http_client.hpp"

#include <httplib.h>

#include "tava/core/error.hpp"

namespace tava::server {

void parse_http_url(const std::string& url, std::string& host, int& port, bool* tls) {
  const auto bad = [&] {
    return InvalidInput("--url: '" + url +
                        "' is not of the form http://HOST:PORT or https://HOST:PORT (e.g. http://127.0.0.1:8080)");
  };
  const bool https = url.rfind("https://", 0) == 0;
  if (!https && url.rfind("http://", 0) != 0) throw bad();
  if (tls) *tls = https;
  std::string rest = url.substr(https ? 8 : 7);
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || rest.find('/') != std::string::npos) throw bad();
  host = rest.substr(0, colon);
  const std::string p = rest.substr(colon + 1);
  if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) throw bad();
  port = std::stoi(p);
  if (port < 1 || port > 65535) throw bad();
}

struct HttpClient::Impl {
  std::unique_ptr<httplib::ClientImpl> client;  // plain or TLS
};

HttpClient::HttpClient(const std::string& url, double read_timeout_s) : impl_(std::make_unique<Impl>()) {
  std::string host;
  int port = 0;
  bool tls = false;
  parse_http_url(url, host, port, &tls);
  if (tls) {
    // The server's certificate is verified: against $SSL_CERT_FILE when set (a test's or a lab's own CA; tava
    // loadtest --ca-cert sets it), else the system's CAs.
    auto https = std::make_unique<httplib::SSLClient>(host, port);
    https->enable_server_certificate_verification(true);
    if (const char* ca = std::getenv("SSL_CERT_FILE"); ca != nullptr && *ca != '\0') https->set_ca_cert_path(ca);
    impl_->client = std::move(https);
  } else {
    impl_->client = std::make_unique<httplib::ClientImpl>(host, port);
  }
  impl_->client->set_keep_alive(true);
  impl_->client->set_tcp_nodelay(true);
  impl_->client->set_connection_timeout(2, 0);
  const auto seconds = static_cast<time_t>(read_timeout_s);
  impl_->client->set_read_timeout(seconds, static_cast<time_t>((read_timeout_s - static_cast<double>(seconds)) * 1e6));
  impl_->client->set_write_timeout(10, 0);
}

HttpClient::~HttpClient() = default;

namespace {
HttpReply reply_of(const httplib::Result& r) {
  HttpReply out;
  if (!r) {
    out.error = r.error() == httplib::Error::SSLServerVerification
                    ? "the server's TLS certificate is not trusted (a self-signed one: pass --ca-cert FILE)"
                    : httplib::to_string(r.error());
    return out;
  }
  out.status = r->status;
  out.body = r->body;
  out.content_type = r->get_header_value("Content-Type");
  return out;
}
httplib::Headers headers_of(const std::string& token, const std::string& tab) {
  httplib::Headers h;
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  if (!tab.empty()) h.emplace("Tava-Tab", tab);
  return h;
}
}  // namespace

HttpReply HttpClient::get(const std::string& path, const std::string& token, const std::string& tab) {
  return reply_of(impl_->client->Get(path.c_str(), headers_of(token, tab)));
}

HttpReply HttpClient::post(const std::string& path, const std::string& token, const std::string& body,
                           const std::string& tab) {
  return reply_of(impl_->client->Post(path.c_str(), headers_of(token, tab), body, "application/json"));
}

}  // namespace tava::server

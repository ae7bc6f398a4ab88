// A small blocking HTTP/1.1 client with keep-alive (cpp-httplib, included only by http_client.cpp): the
// transport of the load generator and of the reliability tests. One client per thread; not thread-safe.
#pragma once

#include <memory>
#include <string>

namespace tava::server {

struct HttpReply {
  int status = 0;  // 0: no HTTP answer (connection refused, reset, timeout)
  std::string body;
  std::string content_type;
  std::string error;  // what went wrong when status == 0
};

class HttpClient {
 public:
  // `url`: http://host:port or https://host:port (no path; the certificate is checked against $SSL_CERT_FILE
  // when set, else the system's CAs). Throws InvalidInput for anything else.
  explicit HttpClient(const std::string& url, double read_timeout_s = 30.0);
  ~HttpClient();
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  // `token` (if not empty) is sent as "Authorization: Bearer <token>", `tab` (if not empty) as "Tava-Tab: <tab>";
  // `body` as application/json.
  HttpReply get(const std::string& path, const std::string& token = "", const std::string& tab = "");
  HttpReply post(const std::string& path, const std::string& token, const std::string& body,
                 const std::string& tab = "");

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "http[s]://host:port" → host and port (and whether it is https); InvalidInput otherwise.
void parse_http_url(const std::string& url, std::string& host, int& port, bool* tls = nullptr);

}  // namespace tava::server

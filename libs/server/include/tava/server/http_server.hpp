// The transport: an event-driven HTTP/1.1 server (Boost.Beast on Asio, included only by http_server.cpp) that
// hands /api/ requests to the api layer, streams the admin events (server-sent events), and serves the static
// testbed from a web folder: /s/<study> (any study served) → participant/index.html, /admin → admin/index.html,
// /static/<folder>/<file> → the page files (participant/, admin/, common/, vendor/ only; never outside).
//
// Connections are read and written by a few event-loop threads that never block; an idle or slow connection
// holds no thread and costs no CPU. The API calls (which may wait for the database) run on a separate pool of
// service threads. Every limit below is enforced on the bytes as they arrive, whatever the framing, and the
// transport's refusals get the api layer's JSON error body (Api::status_response).
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "tava/server/service.hpp"

namespace tava::server {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (see HttpServer::port())
  std::string web_root = "web";
  int threads = 32;    // service threads: the API calls run here (a call may wait for the disk)
  int io_threads = 0;  // event-loop threads (0: one per 4 cores, 1 to 4)

  std::size_t max_connections = 10000;           // open connections in all (also capped by the fd limit)
  std::size_t max_connections_per_client = 256;  // open connections from one client address
  std::size_t max_connections_per_64 = 1024;     // open connections from one IPv6 /64
  std::size_t max_connections_per_24 = 0;        // open connections from one IPv4 /24 (0: no such cap)
  // Above 80 % of max_connections, each new connection closes one that is idle or has not completed its
  // request: of the client address holding the most, the one waiting longest (a trusted proxy's count too).
  std::size_t max_header_bytes = 16 * 1024;           // request line + headers: 431 beyond
  std::size_t max_body_bytes = 1u << 20;              // body, whatever the framing: 413 beyond
  int max_json_depth = 32;                            // nesting of a JSON body: 400 beyond (checked before parsing)
  std::chrono::milliseconds request_timeout{10'000};  // first byte to last byte of a request: 408 and closed
  std::chrono::milliseconds idle_timeout{30'000};     // a keep-alive connection with no request is closed
  std::chrono::milliseconds write_timeout{30'000};    // a client that does not take a response is closed
  std::chrono::milliseconds tls_handshake_timeout{5'000};  // a TLS handshake not done by then: closed
  std::size_t max_event_streams = 32;                      // admin event streams open at once: 503 beyond

  // HTTPS: a PEM certificate chain and its private key (both, or neither: plain HTTP). With TLS every response
  // carries Strict-Transport-Security.
  std::string tls_cert{}, tls_key{};
  // Reverse proxies (IP addresses) whose `proxy_header` names the client; from any other peer it is ignored. The
  // client address is what the per-client limits and the access log use; a trusted proxy's connections count
  // towards max_connections only.
  std::vector<std::string> trusted_proxies{};
  // The one header believed from a trusted proxy: "x-forwarded-for" (what docs/deploy/nginx.conf sets) or
  // "forwarded" (RFC 7239). The other is ignored, whoever sent it.
  std::string proxy_header = "x-forwarded-for";
  std::string access_log{};  // a file: one JSON line per request (empty: none)
  int admin_free_tries = 5;  // wrong admin credentials in a row from one address before it is locked out
};

class HttpServer {
 public:
  HttpServer(Studies& studies, HttpOptions options);
  ~HttpServer();  // stops and joins
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds the socket; returns the port. Throws tava::Error (exit code 74) when it cannot.
  int bind();
  // Serves until stop() (binds first if needed). Blocking.
  void run();
  // bind() and run() on a background thread.
  void start();
  // Thread-safe and idempotent: ends the event streams, stops accepting, lets run() return.
  void stop();
  [[nodiscard]] int port() const;
  // Connections open now (for tests and the admin page).
  [[nodiscard]] std::size_t connections() const;

  struct Impl;  // http_server.cpp only

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tava::server

// The only file of libs/server that includes the HTTP library.
#include "tava/server/http_server.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "tava/server/api.hpp"

namespace tava::server {

namespace fs = std::filesystem;

namespace {

std::string content_type(const fs::path& path) {
  static const std::map<std::string, std::string> types{
      {".html", "text/html; charset=utf-8"}, {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"}, {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"}, {".json", "application/json"}, {".map", "application/json"},
      {".svg", "image/svg+xml"}, {".png", "image/png"}, {".jpg", "image/jpeg"}, {".jpeg", "image/jpeg"},
      {".gif", "image/gif"}, {".ico", "image/x-icon"}, {".woff", "font/woff"}, {".woff2", "font/woff2"},
      {".ttf", "font/ttf"}, {".txt", "text/plain; charset=utf-8"}, {".wasm", "application/wasm"},
      {".mp3", "audio/mpeg"}, {".wav", "audio/wav"}, {".webp", "image/webp"}};
  const auto it = types.find(path.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

// Worker threads for the connections: `min` at start, one more whenever a connection arrives while every
// thread is busy (each open keep-alive connection, and each event stream, holds a thread for its lifetime),
// up to `max`; started threads stay until shutdown. So a burst of participants never queues behind idle
// keep-alive connections, as it would in a fixed pool.
class ElasticPool final : public httplib::TaskQueue {
 public:
  ElasticPool(std::size_t min, std::size_t max) : min_(min), max_(std::max(min, max)) {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < min_; ++i) start_locked();
  }
  ~ElasticPool() override { shutdown(); }
  ElasticPool(const ElasticPool&) = delete;
  ElasticPool& operator=(const ElasticPool&) = delete;

  void enqueue(std::function<void()> fn) override {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      jobs_.push_back(std::move(fn));
      if (idle_ < jobs_.size() && threads_ < max_) start_locked();
    }
    cv_.notify_one();
  }

  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      if (stopping_ && workers_.empty()) return;
      stopping_ = true;
    }
    cv_.notify_all();
    std::vector<std::thread> workers;
    {
      std::lock_guard lock(mutex_);
      workers.swap(workers_);
    }
    for (auto& t : workers) {
      if (t.joinable()) t.join();
    }
  }

 private:
  void start_locked() {
    ++threads_;
    workers_.emplace_back([this] { work(); });
  }
  void work() {
    std::unique_lock lock(mutex_);
    for (;;) {
      ++idle_;
      cv_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      --idle_;
      if (jobs_.empty()) break;  // stopping, and nothing left to do
      auto job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      job();
      lock.lock();
    }
  }

  std::size_t min_, max_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> workers_;
  std::size_t threads_ = 0, idle_ = 0;
  bool stopping_ = false;
};

// Headers on every response (security.md of the issue: CSP with frame-ancestors, nosniff, no referrer so the
// admin link's ?token= never leaves in a Referer header, no framing).
const httplib::Headers& security_headers() {
  static const httplib::Headers headers{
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

void send(httplib::Response& out, const Response& r) {
  out.status = r.status;
  for (const auto& [k, v] : r.headers) out.set_header(k, v);
  out.set_content(r.body, r.content_type);
}

Request to_request(const httplib::Request& in) {
  Request r;
  r.method = in.method;
  r.path = in.path;
  for (const auto& [k, v] : in.params) r.query.emplace(k, v);
  r.authorization = in.get_header_value("Authorization");
  r.content_type = in.get_header_value("Content-Type");
  r.client = in.remote_addr;
  r.body = in.body;
  return r;
}

void not_found_page(httplib::Response& out, const std::string& what) {
  out.status = 404;
  out.set_content(what + "\n", "text/plain; charset=utf-8");
}

}  // namespace

struct HttpServer::Impl {
  Impl(Service& s, HttpOptions o) : service(s), api(s), options(std::move(o)) {}

  Service& service;
  Api api;
  HttpOptions options;
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> stopped{false}, listening{false}, returned{false};

  void listen() {
    listening = true;
    if (!stopped) server.listen_after_bind();
    returned = true;
  }
  int port = -1;
  socket_t listen_socket = -1;
  fs::path root;

  // A file under the web root; nothing outside it (after resolving "..", symlinks).
  void serve_file(const std::string& relative, httplib::Response& out) const {
    std::error_code ec;
    if (relative.find('\0') != std::string::npos) return not_found_page(out, "not found");
    const fs::path full = fs::weakly_canonical(root / fs::path(relative).relative_path(), ec);
    const std::string prefix = root.string() + "/";
    if (ec || full.string().rfind(prefix, 0) != 0 || !fs::is_regular_file(full, ec)) {
      return not_found_page(out, "not found: " + relative);
    }
    std::ifstream in(full, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    out.set_header("Cache-Control", "no-cache");
    out.set_content(text.str(), content_type(full));
  }

  void setup() {
    std::error_code ec;
    root = fs::weakly_canonical(fs::absolute(options.web_root), ec);
    const auto threads = static_cast<std::size_t>(std::max(4, options.threads));
    const auto max_threads = static_cast<std::size_t>(std::max(options.threads, options.max_threads));
    server.new_task_queue = [threads, max_threads] { return new ElasticPool(threads, max_threads); };
    server.set_payload_max_length(options.max_body_bytes);  // larger bodies: 413, never read into memory
    server.set_keep_alive_timeout(5);
    server.set_keep_alive_max_count(100000);
    server.set_tcp_nodelay(true);
    server.set_default_headers(security_headers());
    // httplib listens with a backlog of 5: a burst of participants connecting at once overflows it (dropped
    // handshakes, resent after a second). The listening socket is caught here and given a real backlog.
    server.set_socket_options([this](socket_t sock) {
      httplib::default_socket_options(sock);
      listen_socket = sock;
    });
    // Responses the transport makes itself (413 body too large, 400 malformed request, 404 outside every
    // route): the api layer's JSON error for the status.
    server.set_error_handler(httplib::Server::HandlerWithResponse(
        [](const httplib::Request&, httplib::Response& out) {
          if (!out.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          send(out, Api::status_response(out.status));
          return httplib::Server::HandlerResponse::Handled;
        }));

    // Admin events (server-sent events): "event: participant" with a JSON line per change.
    server.Get("/api/admin/events", [this](const httplib::Request& in, httplib::Response& out) {
      const Request request = to_request(in);
      if (auto denied = api.authorize_admin(request)) return send(out, *denied);
      auto cursor = std::make_shared<std::uint64_t>(service.events().head());
      const std::string last = in.get_header_value("Last-Event-ID");
      if (!last.empty()) {
        try {
          *cursor = std::min<std::uint64_t>(std::stoull(last), *cursor);
        } catch (const std::exception&) {
        }
      }
      out.set_header("Cache-Control", "no-store");
      out.set_header("X-Accel-Buffering", "no");
      auto greeted = std::make_shared<bool>(false);
      out.set_chunked_content_provider("text/event-stream", [this, cursor, greeted](std::size_t, httplib::DataSink& sink) {
        if (!*greeted) {
          *greeted = true;
          const std::string hello = "retry: 3000\n: connected to " + service.study_id() + "\n\n";
          return sink.write(hello.data(), hello.size());
        }
        const auto events = service.events().wait(*cursor, std::chrono::seconds(15));
        if (!events) {  // shutting down
          sink.done();
          return true;
        }
        std::string text = events->empty() ? ": keep-alive\n\n" : "";
        for (const auto& e : *events) text += "id: " + std::to_string(e.id) + "\nevent: " + e.name + "\ndata: " + e.data + "\n\n";
        if (!sink.is_writable()) return false;
        return sink.write(text.data(), text.size());
      });
    });

    const auto api_handler = [this](const httplib::Request& in, httplib::Response& out) {
      send(out, api.handle(to_request(in)));
    };
    server.Get(R"(/api/.*)", api_handler);
    server.Post(R"(/api/.*)", api_handler);
    server.Put(R"(/api/.*)", api_handler);
    server.Delete(R"(/api/.*)", api_handler);
    server.Patch(R"(/api/.*)", api_handler);

    server.Get("/", [this](const httplib::Request&, httplib::Response& out) {
      out.set_redirect("/s/" + service.study_id());
    });
    server.Get(R"(/s/([^/]+)/?)", [this](const httplib::Request& in, httplib::Response& out) {
      if (in.matches[1] != service.study_id()) {
        return not_found_page(out, "no study '" + std::string(in.matches[1]) + "' here (this server runs '" + service.study_id() + "')");
      }
      serve_file("participant/index.html", out);
    });
    server.Get(R"(/admin/?)", [this](const httplib::Request&, httplib::Response& out) { serve_file("admin/index.html", out); });
    server.Get(R"(/static/(.+))", [this](const httplib::Request& in, httplib::Response& out) {
      serve_file(in.matches[1].str(), out);
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& out, std::exception_ptr e) {
      send(out, Api::error_response(e));
    });
  }
};

HttpServer::HttpServer(Service& service, HttpOptions options) : impl_(std::make_unique<Impl>(service, std::move(options))) {
  impl_->setup();
}

HttpServer::~HttpServer() {
  stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int HttpServer::bind() {
  if (impl_->port >= 0) return impl_->port;
  const auto& o = impl_->options;
  if (o.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(o.host);
  } else if (impl_->server.bind_to_port(o.host, o.port)) {
    impl_->port = o.port;
  }
  if (impl_->port > 0 && impl_->listen_socket >= 0) ::listen(impl_->listen_socket, 4096);
  if (impl_->port <= 0) {
    impl_->port = -1;
    throw Error("serve: cannot listen on " + o.host + ":" + std::to_string(o.port) + " (in use, or not an address of this machine)", 74);
  }
  return impl_->port;
}

void HttpServer::run() {
  bind();
  impl_->listen();
}

void HttpServer::start() {
  bind();  // listening from here on: connections wait in the backlog until the accept loop runs
  impl_->thread = std::thread([this] { impl_->listen(); });
}

void HttpServer::stop() {
  if (impl_->stopped.exchange(true)) return;
  impl_->service.events().close();
  // httplib's stop() does nothing before its accept loop runs: wait for it (or for listen() to give up).
  if (impl_->listening) {
    while (!impl_->server.is_running() && !impl_->returned) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->server.stop();
}

int HttpServer::port() const { return impl_->port; }

}  // namespace tava::server

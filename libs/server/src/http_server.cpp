// The connection code of the server, the only file of libs/server that includes the HTTP server library
// (Boost.Beast on Boost.Asio). What it writes comes from files of their own: the pages (web_files), the client
// address behind trusted proxies (proxy), the access log (access_log), the event stream's bytes (event_stream).
//
// A connection is a chain of asynchronous operations on its own strand: wait for a request's first byte
// (idle_timeout), read its header (header limit) and body (body limit) under one deadline (request_timeout),
// hand the request to a service thread, write the response (write_timeout), and start over while the client
// keeps the connection alive. No operation blocks an event-loop thread, so a connection that sends slowly or
// not at all holds a socket and a few hundred bytes, never a thread.
#include "tava/server/http_server.hpp"

#include <sys/resource.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "access_log.hpp"
#include "event_stream.hpp"
#include "proxy.hpp"
#include "tava/server/api.hpp"
#include "tava/server/connection_limits.hpp"
#include "web_files.hpp"

namespace tava::server {

namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decoding of a path or query component (`plus_is_space` for queries). Bad escapes stay as they are.
std::string url_decode(std::string_view in, bool plus_is_space) {
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '%' && i + 2 < in.size() && hex_value(in[i + 1]) >= 0 && hex_value(in[i + 2]) >= 0) {
      out += static_cast<char>(hex_value(in[i + 1]) * 16 + hex_value(in[i + 2]));
      i += 2;
    } else if (plus_is_space && in[i] == '+') {
      out += ' ';
    } else {
      out += in[i];
    }
  }
  return out;
}

// A response written in one piece by a refused connection (before any parsing): the JSON error of `status`.
std::string canned(int status) {
  const Response r = Api::status_response(status);
  std::string out = "HTTP/1.1 " + std::to_string(status) + (status == 503 ? " Service Unavailable" : " Error") +
                    "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(r.body.size()) +
                    "\r\nConnection: close\r\nRetry-After: 5\r\nCache-Control: no-store\r\n";
  for (const auto& [k, v] : security_headers()) out += k + ": " + v + "\r\n";
  return out + "\r\n" + r.body;
}

// The connections the open-file limit allows (raised to its hard limit), keeping 64 descriptors for the
// database, the web files and the listening socket.
std::size_t connection_limit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return 1024 - 64;
  if (limit.rlim_cur < limit.rlim_max) {
    limit.rlim_cur = limit.rlim_max;
    setrlimit(RLIMIT_NOFILE, &limit);
    getrlimit(RLIMIT_NOFILE, &limit);
  }
  const std::size_t fds =
      limit.rlim_cur == RLIM_INFINITY ? std::size_t{1} << 20 : static_cast<std::size_t>(limit.rlim_cur);
  return fds > 128 ? fds - 64 : 64;
}

}  // namespace

struct HttpServer::Impl {
  Impl(Studies& s, HttpOptions o)
      : studies(s),
        options(std::move(o)),
        api(s, ApiLimits{options.max_json_depth, options.admin_free_tries}),
        limits(ConnectionCaps{std::min(options.max_connections, connection_limit()), options.max_connections_per_client,
                              options.max_connections_per_64, options.max_connections_per_24}),
        access_log(options.access_log),
        ioc(io_thread_count()),
        acceptor(ioc),
        workers(static_cast<std::size_t>(std::max(1, options.threads))) {
    std::error_code ec;
    root = fs::weakly_canonical(fs::absolute(options.web_root), ec);
    for (const auto& a : options.trusted_proxies) {
      const std::string c = canonical_address(a);
      if (c.empty()) throw InvalidInput("--trusted-proxy: '" + brief(a) + "' is not an IP address");
      trusted.insert(c);
    }
    if (options.proxy_header != "x-forwarded-for" && options.proxy_header != "forwarded") {
      throw InvalidInput("--proxy-header: '" + brief(options.proxy_header) +
                         "' is neither x-forwarded-for nor forwarded");
    }
    forwarded_header = options.proxy_header == "forwarded";
    if (!options.tls_cert.empty() || !options.tls_key.empty()) setup_tls();
  }

  // The certificate chain and key (PEM files); a clear error when one cannot be read or they do not match.
  void setup_tls() {
    const auto& o = options;
    if (o.tls_cert.empty() || o.tls_key.empty()) throw InvalidInput("--tls-cert and --tls-key: give both, or neither");
    for (const auto& [option, file] : {std::pair{"--tls-cert", o.tls_cert}, std::pair{"--tls-key", o.tls_key}}) {
      std::ifstream probe(file);
      if (!probe) throw InvalidInput(std::string(option) + ": cannot read '" + file + "'");
    }
    tls.emplace(asio::ssl::context::tls_server);
    tls->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                     asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1 |
                     asio::ssl::context::single_dh_use);
    beast::error_code ec;
    tls->use_certificate_chain_file(o.tls_cert, ec);
    if (ec) throw InvalidInput("--tls-cert: '" + o.tls_cert + "' is not a PEM certificate (" + ec.message() + ")");
    tls->use_private_key_file(o.tls_key, asio::ssl::context::pem, ec);
    if (ec && ec.message().find("mismatch") == std::string::npos) {
      throw InvalidInput("--tls-key: '" + o.tls_key + "' is not a PEM private key (" + ec.message() + ")");
    }
    if (ec || SSL_CTX_check_private_key(tls->native_handle()) != 1) {
      throw InvalidInput("--tls-key: '" + o.tls_key + "' is not the key of the certificate '" + o.tls_cert + "'");
    }
    // TLS 1.2: forward-secret AEAD suites only (Mozilla's "intermediate"); TLS 1.3's suites all are. The
    // buffers of an idle connection are given back between records.
    SSL_CTX_set_cipher_list(tls->native_handle(),
                            "ECDHE-ECDSA-AES128-GCM-SHA256:ECDHE-RSA-AES128-GCM-SHA256:ECDHE-ECDSA-AES256-GCM-SHA384:"
                            "ECDHE-RSA-AES256-GCM-SHA384:ECDHE-ECDSA-CHACHA20-POLY1305:ECDHE-RSA-CHACHA20-POLY1305");
    SSL_CTX_set_options(tls->native_handle(), SSL_OP_NO_RENEGOTIATION);
    SSL_CTX_set_mode(tls->native_handle(), SSL_MODE_RELEASE_BUFFERS);
  }

  int io_thread_count() const {
    if (options.io_threads > 0) return options.io_threads;
    // One loop per four cores: a loop only parses and writes (on 2 cores, a second loop cost 25 % more CPU per
    // request in a closed-loop tava loadtest, for the same throughput).
    return static_cast<int>(std::clamp(std::thread::hardware_concurrency() / 4, 1u, 4u));
  }

  Studies& studies;
  HttpOptions options;
  Api api;
  ConnectionLimits limits;
  std::set<std::string> trusted;  // proxies whose proxy header is believed
  bool forwarded_header = false;  // that header: Forwarded (else X-Forwarded-For)
  std::optional<asio::ssl::context> tls;
  AccessLog access_log;
  std::atomic<std::size_t> event_streams{0};
  asio::io_context ioc;
  tcp::acceptor acceptor;
  asio::thread_pool workers;
  fs::path root;
  int port = -1;
  std::atomic<bool> stopped{false};
  std::mutex run_mutex;
  std::thread thread;

  void accept();

  // Everything but the event stream; runs on a service thread.
  Response respond(const Request& r) const {
    if (r.path.rfind("/api/", 0) == 0) return api.handle(r);
    std::vector<std::string> names;
    for (const Service* s : studies.all()) names.push_back(s->study_id());
    return page_response(r, root, names, api);
  }
};

namespace {

// The read buffer holds at most the header limit and this much more: a chunk line (size and extensions) or
// the trailers that do not fit are refused (400), never buffered.
constexpr std::size_t kChunkLineBytes = 4096;

// `Stream`: beast::tcp_stream (plain HTTP) or beast::ssl_stream<beast::tcp_stream> (TLS).
template <class Stream>
class Connection : public std::enable_shared_from_this<Connection<Stream>> {
  static constexpr bool tls = !std::is_same_v<Stream, beast::tcp_stream>;

 public:
  Connection(HttpServer::Impl& server, Stream stream, std::string peer, bool proxy, ConnectionLimits::Id id)
      : server_(server),
        stream_(std::move(stream)),
        deadline_(stream_.get_executor()),
        peer_(std::move(peer)),
        proxy_(proxy),
        id_(id),
        buffer_(server.options.max_header_bytes + kChunkLineBytes) {}
  ~Connection() {
    if (subscription_ != 0) hub_->unsubscribe(subscription_);
    if (streaming_) --server_.event_streams;
    server_.limits.release(id_);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void start() {
    std::weak_ptr<Connection> weak = this->shared_from_this();
    server_.limits.attach(id_, [weak] {
      if (auto self = weak.lock()) asio::post(self->stream_.get_executor(), [self] { self->close(); });
    });
    asio::dispatch(stream_.get_executor(), [self = this->shared_from_this()] {
      if constexpr (tls) {
        self->socket_layer().expires_after(self->options().tls_handshake_timeout);
        self->stream_.async_handshake(asio::ssl::stream_base::server, [self](beast::error_code ec) {
          if (ec) return self->close();
          self->wait_for_request();
        });
      } else {
        self->wait_for_request();
      }
    });
  }

 private:
  using std::enable_shared_from_this<Connection<Stream>>::shared_from_this;
  beast::tcp_stream& socket_layer() { return beast::get_lowest_layer(stream_); }
  using Parser = http::request_parser<http::string_body>;
  const HttpOptions& options() const { return server_.options; }

  // Keep-alive: wait (idle_timeout) for the next request's first byte, unless it is already buffered.
  void wait_for_request() {
    server_.limits.idle(id_);
    if (buffer_.size() > 0) return read_header();
    socket_layer().expires_after(options().idle_timeout);
    stream_.async_read_some(buffer_.prepare(4096), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) return self->close();  // idle too long, or the client went away
      self->buffer_.commit(n);
      self->read_header();
    });
  }

  // From the first byte on, the whole request must arrive within request_timeout. The deadline has its own
  // timer (the stream's own timeout would close the socket, and the client would not learn why): when it
  // fires, the pending read is cancelled and the client is answered 408.
  void read_header() {
    socket_layer().expires_never();
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(std::min<std::size_t>(options().max_header_bytes, UINT32_MAX)));
    parser_->body_limit(options().max_body_bytes);
    reading_ = true;
    timed_out_ = false;
    deadline_.expires_after(options().request_timeout);
    deadline_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || !self->reading_) return;
      self->timed_out_ = true;
      beast::error_code ignored;
      self->socket_layer().socket().cancel(ignored);
    });
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
  }

  void on_header(beast::error_code ec) {
    if (ec) return refuse_read_error(ec);
    const auto& req = parser_->get();
    // Framing (RFC 9112 §6): one Content-Length of decimal digits, or chunked alone; anything else is 400.
    const auto lengths = req.count(http::field::content_length);
    if (lengths > 1) return refuse(400);
    if (lengths == 1) {
      const auto v = req[http::field::content_length];
      if (v.empty() || v.find_first_not_of("0123456789") != beast::string_view::npos) return refuse(400);
    }
    if (req.count(http::field::transfer_encoding) > 0) {
      if (req.count(http::field::transfer_encoding) > 1 ||
          !beast::iequals(req[http::field::transfer_encoding], "chunked")) {
        return refuse(400);
      }
    }
    if (req.version() != 11 && req.version() != 10) return refuse(400);
    // RFC 9112: chunked is HTTP/1.1 only (§6.1); an HTTP/1.1 request has exactly one Host (§3.2).
    if (req.version() == 10 && req.count(http::field::transfer_encoding) > 0) return refuse(400);
    if (req.version() == 11 && req.count(http::field::host) != 1) return refuse(400);
    if (const auto length = parser_->content_length(); length && *length > options().max_body_bytes) return refuse(413);
    if (parser_->is_done()) return on_request();
    if (beast::iequals(req[http::field::expect], "100-continue")) {
      auto reply = std::make_shared<std::string>("HTTP/1.1 100 Continue\r\n\r\n");
      asio::async_write(stream_, asio::buffer(*reply),
                        [self = shared_from_this(), reply](beast::error_code e, std::size_t) {
                          if (e) return self->close();
                          self->read_body();
                        });
      return;
    }
    read_body();
  }

  void read_body() {
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->refuse_read_error(ec);
      self->on_request();
    });
  }

  void refuse_read_error(beast::error_code ec) {
    end_reading();
    if (timed_out_) return refuse(408);
    if (ec == http::error::end_of_stream || ec == asio::error::eof || ec == asio::error::connection_reset ||
        ec == asio::error::operation_aborted) {
      return close();
    }
    if (ec == http::error::header_limit) return refuse(431);
    if (ec == http::error::body_limit) return refuse(413);
    // The buffer holds a header, a chunk line or the trailers: one of them is longer than the limits.
    if (ec == http::error::buffer_overflow) return refuse(parser_->is_header_done() ? 400 : 431);
    return refuse(400);
  }

  void end_reading() {
    reading_ = false;
    deadline_.cancel();
  }

  void on_request() {
    end_reading();
    server_.limits.busy(id_);
    if (timed_out_) return refuse(408);
    auto& in = parser_->get();
    auto request = std::make_shared<Request>();
    request->method = std::string(in.method_string());
    const std::string target(in.target());
    const auto q = target.find('?');
    request->path = url_decode(std::string_view(target).substr(0, q), false);
    if (q != std::string::npos) {
      std::string_view query = std::string_view(target).substr(q + 1);
      while (!query.empty()) {
        const auto amp = query.find('&');
        const std::string_view pair = query.substr(0, amp);
        const auto eq = pair.find('=');
        if (!pair.empty()) {
          request->query.emplace(url_decode(pair.substr(0, eq), true),
                                 eq == std::string_view::npos ? "" : url_decode(pair.substr(eq + 1), true));
        }
        if (amp == std::string_view::npos) break;
        query.remove_prefix(amp + 1);
      }
    }
    request->authorization = std::string(in[http::field::authorization]);
    request->content_type = std::string(in[http::field::content_type]);
    request->cookie = std::string(in[http::field::cookie]);
    request->tab = std::string(in["Tava-Tab"]);
    request->csrf = std::string(in["X-CSRF-Token"]);
    request->secure = tls || (proxy_ && beast::iequals(in["X-Forwarded-Proto"], "https"));
    request->client = proxy_ ? forwarded_client(peer_,
                                                forwarded_chain(server_.forwarded_header ? in[http::field::forwarded]
                                                                                         : in["X-Forwarded-For"],
                                                                server_.forwarded_header),
                                                server_.trusted)
                             : peer_;
    client_ = request->client;
    method_ = request->method;
    path_ = request->path;
    started_ = Clock::now();
    request->body = std::move(in.body());
    keep_alive_ = in.keep_alive();
    http10_ = in.version() == 10;
    head_ = in.method() == http::verb::head;
    if (request->method == "GET" && request->path == "/api/admin/events") {
      return start_event_stream(*request, std::string(in["Last-Event-ID"]));
    }

    // The call runs on a service thread; its response is written back on this connection's strand.
    asio::post(server_.workers, [self = shared_from_this(), request] {
      Response response = self->server_.respond(*request);
      asio::post(self->stream_.get_executor(), [self, response = std::move(response)]() mutable {
        self->write(std::move(response), self->keep_alive_);
      });
    });
  }

  static void add_headers(http::response<http::string_body>& res, const Response& r) {
    for (const auto& [k, v] : security_headers()) res.set(k, v);
    if constexpr (tls) res.set("Strict-Transport-Security", "max-age=31536000");
    for (const auto& [k, v] : r.headers) res.set(k, v);
  }

  void write(Response r, bool keep_alive) {
    if (server_.access_log.enabled()) {
      server_.access_log.write(client_.empty() ? peer_ : client_, method_.empty() ? "-" : method_, path_, r.status,
                               std::chrono::duration<double, std::milli>(Clock::now() - started_).count());
    }
    if (r.stream) return write_stream(std::move(r), keep_alive);
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(r.status), 11);
    add_headers(*res, r);
    res->set(http::field::content_type, r.content_type);
    res->keep_alive(keep_alive);
    res->body() = std::move(r.body);
    res->prepare_payload();
    if (head_) res->body().clear();  // the headers of the GET, without its body
    // A large download (a CSV export) may take longer: 1 ms more per 64 bytes (the client takes ≥ 64 KB/s).
    socket_layer().expires_after(options().write_timeout + std::chrono::milliseconds(res->body().size() / 64));
    http::async_write(stream_, *res, [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      if (!keep_alive) return self->finish();
      self->wait_for_request();
    });
  }

  // A body produced in pieces (a CSV export): each piece is produced on a service thread only once the one
  // before was sent, so the connection holds one piece (≈ kExportPiece) whatever the size of the body. Chunked
  // (HTTP/1.0: the bytes as they are, then the connection is closed). A producer that throws ends the
  // connection without the last chunk, so the client sees a cut body, never a short one taken as whole.
  void write_stream(Response r, bool keep_alive) {
    if (http10_) keep_alive = false;
    std::string head = "HTTP/1.1 200 OK\r\n";
    for (const auto& [k, v] : security_headers()) head += k + ": " + v + "\r\n";
    if constexpr (tls) head += "Strict-Transport-Security: max-age=31536000\r\n";
    for (const auto& [k, v] : r.headers) head += k + ": " + v + "\r\n";
    head += "Content-Type: " + r.content_type + "\r\n";
    if (!http10_) head += "Transfer-Encoding: chunked\r\n";
    if (!keep_alive) head += "Connection: close\r\n";
    head += "\r\n";
    if (head_) return send_piece(std::move(head), true, keep_alive);
    producer_ = std::move(r.stream);
    produce(std::move(head), keep_alive);
  }

  void produce(std::string framed, bool keep_alive) {
    asio::post(server_.workers, [self = shared_from_this(), framed = std::move(framed), keep_alive]() mutable {
      std::string piece;
      bool more = false;
      try {
        more = self->producer_(piece);
      } catch (const std::exception&) {
        return asio::post(self->stream_.get_executor(), [self] { self->close(); });
      }
      if (!piece.empty()) framed += self->http10_ ? piece : http_chunk(piece);
      if (!more && !self->http10_) framed += kLastChunk;
      asio::post(self->stream_.get_executor(), [self, framed = std::move(framed), more, keep_alive]() mutable {
        self->send_piece(std::move(framed), !more, keep_alive);
      });
    });
  }

  // The write-timeout rule of write(), per piece: a client that takes less than ≈ 64 KB/s is cut off.
  void send_piece(std::string data, bool last, bool keep_alive) {
    auto bytes = std::make_shared<std::string>(std::move(data));
    socket_layer().expires_after(options().write_timeout + std::chrono::milliseconds(bytes->size() / 64));
    asio::async_write(stream_, asio::buffer(*bytes),
                      [self = shared_from_this(), bytes, last, keep_alive](beast::error_code ec, std::size_t) {
                        if (ec) return self->close();
                        if (!last) return self->produce({}, keep_alive);
                        self->producer_ = nullptr;
                        if (!keep_alive) return self->finish();
                        self->wait_for_request();
                      });
  }

  // A request the transport refuses itself (limits, framing, timeouts): its JSON error, then the connection
  // is closed (what else the client sent is not read as a request).
  void refuse(int status) {
    end_reading();
    head_ = false;
    write(Api::status_response(status), false);
  }

  // Half-close, then read and drop what the client still sends for a moment (at most 1 s and 256 KiB), so
  // that it reads the response before the socket is closed (closing with unread bytes resets the connection).
  void finish() {
    socket_layer().expires_after(std::chrono::seconds(1));
    if constexpr (tls) {  // close_notify, then the socket
      stream_.async_shutdown([self = shared_from_this()](beast::error_code) { self->close(); });
    } else {
      beast::error_code ignored;
      socket_layer().socket().shutdown(tcp::socket::shutdown_send, ignored);
      drain();
    }
  }
  void drain() {
    if (!scratch_) scratch_ = std::make_unique<std::array<char, 8192>>();
    stream_.async_read_some(asio::buffer(*scratch_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->drained_ += n;
      if (ec || self->drained_ > (std::size_t{256} << 10)) return self->close();
      self->drain();
    });
  }

  void close() {
    beast::error_code ignored;
    socket_layer().socket().shutdown(tcp::socket::shutdown_both, ignored);
    socket_layer().socket().close(ignored);
  }

  // ---- the admin event stream (server-sent events, chunked) ----

  // `last_event_id`: the EventSource's reconnection header; the stream resumes after that event.
  void start_event_stream(const Request& request, const std::string& last_event_id) {
    Service* study = nullptr;
    if (auto denied = server_.api.authorize_admin(request, &study)) return write(std::move(*denied), false);
    if (server_.event_streams.fetch_add(1) >= options().max_event_streams) {
      --server_.event_streams;
      return write(Api::status_response(503), false);
    }
    streaming_ = true;
    hub_ = &study->events();
    cursor_ = resume_cursor(last_event_id, hub_->head());
    pending_ = event_stream_head(tls, study->study_id());
    std::weak_ptr<Connection> weak = this->shared_from_this();
    subscription_ = hub_->subscribe([weak] {
      if (auto self = weak.lock()) {
        asio::post(self->stream_.get_executor(), [self] { self->pump(false); });
      }
    });
    keep_alive_timer_.emplace(stream_.get_executor());
    tick();
    flush();
    watch_close();
  }

  // The client closing its stream (a reload, a closed tab) ends it at once, and frees its slot. Plain HTTP:
  // bytes the client sends meanwhile are dropped; TLS: any record from the client ends the stream.
  void watch_close() {
    socket_layer().socket().async_wait(tcp::socket::wait_read, [self = shared_from_this()](beast::error_code ec) {
      if (self->ended_) return;
      if (!ec && !tls) {
        auto& socket = self->socket_layer().socket();
        std::array<char, 512> dropped{};
        beast::error_code e;
        socket.non_blocking(true, e);
        const std::size_t n = socket.read_some(asio::buffer(dropped), e);
        if (e == asio::error::would_block || (!e && n > 0)) return self->watch_close();
      }
      self->ended_ = true;
      if (self->keep_alive_timer_) self->keep_alive_timer_->cancel();
      self->close();
    });
  }

  void tick() {
    keep_alive_timer_->expires_after(std::chrono::seconds(15));
    keep_alive_timer_->async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || self->ended_) return;
      self->pump(true);
      self->tick();
    });
  }

  void pump(bool keep_alive_comment) {
    if (ended_) return;
    const auto events = hub_->take(cursor_);
    if (!events) {  // shutting down: end the stream
      ended_ = true;
      pending_ += kLastChunk;
    } else {
      pending_ += events_chunk(*events, keep_alive_comment);
    }
    flush();
  }

  void flush() {
    if (writing_ || pending_.empty()) return;
    writing_ = true;
    auto data = std::make_shared<std::string>(std::move(pending_));
    pending_.clear();
    socket_layer().expires_after(options().write_timeout);
    asio::async_write(stream_, asio::buffer(*data),
                      [self = shared_from_this(), data](beast::error_code ec, std::size_t) {
                        self->writing_ = false;
                        if (ec) {
                          self->ended_ = true;
                          if (self->keep_alive_timer_) self->keep_alive_timer_->cancel();
                          return self->close();
                        }
                        if (self->ended_ && self->pending_.empty()) {
                          if (self->keep_alive_timer_) self->keep_alive_timer_->cancel();
                          return self->finish();
                        }
                        self->flush();
                      });
  }

  HttpServer::Impl& server_;
  Stream stream_;
  asio::steady_timer deadline_;  // of the request being read
  bool reading_ = false, timed_out_ = false;
  std::string peer_;  // the TCP peer's address
  bool proxy_;        // the peer is a trusted proxy: the client is the one it forwards for
  ConnectionLimits::Id id_;
  std::string client_, method_, path_;  // of the request being answered (the access log)
  Clock::time_point started_;
  beast::flat_buffer buffer_;
  std::optional<Parser> parser_;
  bool keep_alive_ = false, head_ = false, http10_ = false;
  CsvProducer producer_;                             // the streamed body being sent (write_stream)
  std::unique_ptr<std::array<char, 8192>> scratch_;  // only while draining (an idle connection holds none)
  std::size_t drained_ = 0;
  // event stream
  bool streaming_ = false, writing_ = false, ended_ = false;
  std::uint64_t cursor_ = 0, subscription_ = 0;
  EventHub* hub_ = nullptr;  // the stream's study's events (subscription_)
  std::string pending_;
  std::optional<asio::steady_timer> keep_alive_timer_;
};

}  // namespace

void HttpServer::Impl::accept() {
  acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == asio::error::operation_aborted || stopped) return;
      // EMFILE and the like: try again shortly rather than spin.
      auto timer = std::make_shared<asio::steady_timer>(ioc, std::chrono::milliseconds(50));
      timer->async_wait([this, timer](beast::error_code) {
        if (!stopped) accept();
      });
      return;
    }
    beast::error_code e;
    const auto remote = socket.remote_endpoint(e);
    const std::string peer = e ? std::string("?") : canonical_address(remote.address().to_string());
    const bool proxy = trusted.count(peer) > 0;
    if (const auto id = limits.acquire(peer, proxy)) {
      socket.set_option(tcp::no_delay(true), e);
      if (tls) {
        using Tls = beast::ssl_stream<beast::tcp_stream>;
        std::make_shared<Connection<Tls>>(*this, Tls(beast::tcp_stream(std::move(socket)), *tls), peer, proxy, id)
            ->start();
      } else {
        std::make_shared<Connection<beast::tcp_stream>>(*this, beast::tcp_stream(std::move(socket)), peer, proxy, id)
            ->start();
      }
    } else {
      // Refused at once, never queued: one write that does not wait (plain HTTP only), then closed.
      static const std::string busy = canned(503);
      socket.non_blocking(true, e);
      if (!tls) socket.write_some(asio::buffer(busy), e);
      socket.shutdown(tcp::socket::shutdown_both, e);
      socket.close(e);
    }
    accept();
  });
}

HttpServer::HttpServer(Studies& studies, HttpOptions options)
    : impl_(std::make_unique<Impl>(studies, std::move(options))) {}

HttpServer::~HttpServer() {
  stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->workers.join();
}

int HttpServer::bind() {
  if (impl_->port >= 0) return impl_->port;
  const auto& o = impl_->options;
  const auto fail = [&](const std::string& why) {
    return Error("serve: cannot listen on " + o.host + ":" + std::to_string(o.port) + " (" + why + ")", ExitCode::io);
  };
  beast::error_code ec;
  const auto address = asio::ip::make_address(o.host, ec);
  if (ec) throw fail("not an IP address of this machine");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(o.port));
  auto& a = impl_->acceptor;
  a.open(endpoint.protocol(), ec);
  if (!ec) a.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(4096, ec);
  if (ec) {
    a.close(ec);
    throw fail("in use, or not an address of this machine");
  }
  impl_->port = a.local_endpoint().port();
  return impl_->port;
}

void HttpServer::run() {
  bind();
  const int extra = impl_->io_thread_count() - 1;
  {
    std::lock_guard lock(impl_->run_mutex);
    if (impl_->stopped) return;
    impl_->accept();
  }
  std::vector<std::thread> loops;
  for (int i = 0; i < extra; ++i) loops.emplace_back([this] { impl_->ioc.run(); });
  impl_->ioc.run();
  for (auto& t : loops) t.join();
}

void HttpServer::start() {
  bind();  // listening from here on: connections wait in the backlog until the event loop runs
  impl_->thread = std::thread([this] { run(); });
}

void HttpServer::stop() {
  std::lock_guard lock(impl_->run_mutex);
  if (impl_->stopped.exchange(true)) return;
  for (Service* s : impl_->studies.all()) s->events().close();
  asio::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
  });
  // The event streams end with their last chunk; everything else is dropped when the loops stop.
  auto timer = std::make_shared<asio::steady_timer>(impl_->ioc, std::chrono::milliseconds(50));
  timer->async_wait([this, timer](beast::error_code) { impl_->ioc.stop(); });
}

int HttpServer::port() const {
  return impl_->port;
}

std::size_t HttpServer::connections() const {
  return impl_->limits.total();
}

}  // namespace tava::server

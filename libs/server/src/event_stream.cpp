#include "event_stream.hpp"

#include <algorithm>
#include <sstream>

#include "web_files.hpp"

namespace tava::server {

std::string http_chunk(const std::string& data) {
  std::ostringstream out;
  out << std::hex << data.size() << "\r\n" << data << "\r\n";
  return out.str();
}

std::string event_stream_head(bool tls, const std::string& study) {
  std::string head =
      "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
      "X-Accel-Buffering: no\r\nTransfer-Encoding: chunked\r\n";
  for (const auto& [k, v] : security_headers()) head += k + ": " + v + "\r\n";
  if (tls) head += "Strict-Transport-Security: max-age=31536000\r\n";
  head += "\r\n";
  return head + http_chunk("retry: 3000\n: connected to " + study + "\n\n");
}

std::string events_chunk(const std::vector<EventHub::Event>& events, bool keep_alive) {
  std::string text;
  for (const auto& e : events)
    text += "id: " + std::to_string(e.id) + "\nevent: " + e.name + "\ndata: " + e.data + "\n\n";
  if (text.empty() && keep_alive) text = ": keep-alive\n\n";
  return text.empty() ? text : http_chunk(text);
}

std::uint64_t resume_cursor(const std::string& last_event_id, std::uint64_t head) {
  if (last_event_id.empty() || last_event_id.size() > 19 ||
      last_event_id.find_first_not_of("0123456789") != std::string::npos)
    return head;
  return std::min<std::uint64_t>(std::stoull(last_event_id), head);
}

}  // namespace tava::server

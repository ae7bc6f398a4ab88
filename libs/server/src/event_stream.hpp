// The bytes of the admin event stream (GET /api/admin/events: server-sent events in chunked transfer): the
// response head, each chunk of events or keep-alive comment, and where a reconnection resumes. The connection
// code (http_server.cpp) writes them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tava/server/event_hub.hpp"

namespace tava::server {

// The response head with the security headers (and HSTS over TLS), then the first chunk: the client's retry
// delay and a comment naming the study.
std::string event_stream_head(bool tls, const std::string& study);
// One chunk of a chunked body (the event stream, the streamed exports).
std::string http_chunk(const std::string& data);
// The events as one chunk ("id:", "event:", "data:" per event); none: a keep-alive comment when `keep_alive`,
// else nothing ("").
std::string events_chunk(const std::vector<EventHub::Event>& events, bool keep_alive);
// The chunked body's end.
inline constexpr const char* kLastChunk = "0\r\n\r\n";
// Where a stream starts: after the event of the EventSource's Last-Event-ID when it is a number not beyond
// `head`, else at `head` (new events only).
std::uint64_t resume_cursor(const std::string& last_event_id, std::uint64_t head);

}  // namespace tava::server

// The client address of a request behind trusted proxies (`--trusted-proxy`, `--proxy-header`): addresses in
// their canonical form and the chain a proxy header says a request came through.
#pragma once

#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace tava::server {

// An IP address in its canonical text form ("::ffff:1.2.3.4" as "1.2.3.4"), or empty when `text` is none.
std::string canonical_address(std::string_view text);

// The addresses a proxy chain says a request came through, nearest last, from the one header believed
// (`forwarded`: `Forwarded: for=…`, RFC 7239, with the quoted, [IPv6]:port and v4:port forms; else
// `X-Forwarded-For`). Entries that are no address ("unknown", obfuscated ids) are kept as empty strings so that
// they stop the walk in forwarded_client().
std::vector<std::string> forwarded_chain(std::string_view header, bool forwarded);

// The client of a request that a trusted proxy forwarded: walking the chain from the nearest hop, the first
// address that is not itself a trusted proxy (a client cannot forge the hops the trusted proxies appended).
// The proxy's own address when the chain says nothing usable.
std::string forwarded_client(const std::string& peer, const std::vector<std::string>& chain,
                             const std::set<std::string>& trusted);

}  // namespace tava::server

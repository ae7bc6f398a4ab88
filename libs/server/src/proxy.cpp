#include "proxy.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>

namespace tava::server {

namespace {

std::string_view trim(std::string_view v) {
  while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
  while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
  return v;
}

// The parameter name "for" of a Forwarded element, in any case (RFC 7239: case-insensitive).
bool is_for(std::string_view name) {
  return name.size() == 3 && std::tolower(static_cast<unsigned char>(name[0])) == 'f' &&
         std::tolower(static_cast<unsigned char>(name[1])) == 'o' &&
         std::tolower(static_cast<unsigned char>(name[2])) == 'r';
}

}  // namespace

std::string canonical_address(std::string_view text) {
  boost::system::error_code ec;
  auto a = boost::asio::ip::make_address(std::string(text), ec);
  if (ec) return "";
  if (a.is_v6() && a.to_v6().is_v4_mapped())
    a = boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, a.to_v6());
  return a.to_string();
}

std::vector<std::string> forwarded_chain(std::string_view header, bool forwarded) {
  std::vector<std::string> chain;
  const auto each = [](std::string_view list, char sep, const auto& f) {
    while (!list.empty()) {
      const auto at = list.find(sep);
      f(trim(list.substr(0, at)));
      if (at == std::string_view::npos) break;
      list.remove_prefix(at + 1);
    }
  };
  if (!forwarded) {
    each(header, ',', [&](std::string_view v) { chain.push_back(canonical_address(v)); });
    return chain;
  }
  each(header, ',', [&](std::string_view element) {
    std::string value;
    bool found = false;
    each(element, ';', [&](std::string_view pair) {
      const auto eq = pair.find('=');
      if (eq == std::string_view::npos || !is_for(trim(pair.substr(0, eq)))) return;
      std::string_view v = trim(pair.substr(eq + 1));
      if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
      if (!v.empty() && v.front() == '[') {
        const auto close = v.find(']');
        v = close == std::string_view::npos ? std::string_view() : v.substr(1, close - 1);
      } else if (std::count(v.begin(), v.end(), ':') == 1) {
        v = v.substr(0, v.find(':'));  // v4:port
      }
      value = canonical_address(v);
      found = true;
    });
    if (found) chain.push_back(value);
  });
  return chain;
}

std::string forwarded_client(const std::string& peer, const std::vector<std::string>& chain,
                             const std::set<std::string>& trusted) {
  std::string client = peer;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    if (it->empty()) break;
    client = *it;
    if (!trusted.count(*it)) break;
  }
  return client;
}

}  // namespace tava::server

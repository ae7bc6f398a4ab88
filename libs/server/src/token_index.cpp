#include "tava/server/token_index.hpp"

#include <algorithm>
#include <random>

namespace tava::server {

std::string random_token() {
  std::random_device device;
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (int i = 0; i < 4; ++i) {
    std::uint32_t word = device();
    for (int k = 0; k < 8; ++k, word >>= 4) out += hex[word & 15u];
  }
  return out;
}

bool tokens_equal(std::string_view a, std::string_view b) {
  // Every byte of the longer string is looked at, whatever differs where: the time depends on the lengths only.
  const std::size_t n = std::max(a.size(), b.size());
  volatile unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto y = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

// SipHash-2-4 (Aumasson & Bernstein): a keyed hash, so which stored tokens a guess is compared with does not
// depend on anything the guesser can predict.
std::uint64_t siphash24(const std::array<std::uint64_t, 2>& key, std::string_view data) {
  const auto rotl = [](std::uint64_t x, int b) { return (x << b) | (x >> (64 - b)); };
  std::uint64_t v0 = 0x736f6d6570736575ULL ^ key[0], v1 = 0x646f72616e646f6dULL ^ key[1];
  std::uint64_t v2 = 0x6c7967656e657261ULL ^ key[0], v3 = 0x7465646279746573ULL ^ key[1];
  const auto round = [&] {
    v0 += v1, v1 = rotl(v1, 13), v1 ^= v0, v0 = rotl(v0, 32);
    v2 += v3, v3 = rotl(v3, 16), v3 ^= v2;
    v0 += v3, v3 = rotl(v3, 21), v3 ^= v0;
    v2 += v1, v1 = rotl(v1, 17), v1 ^= v2, v2 = rotl(v2, 32);
  };
  const std::size_t n = data.size();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t m = 0;
    for (int k = 0; k < 8; ++k) m |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[i + k])) << (8 * k);
    v3 ^= m, round(), round(), v0 ^= m;
  }
  std::uint64_t last = static_cast<std::uint64_t>(n & 0xff) << 56;
  for (int k = 0; i + k < n; ++k)
    last |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[i + k])) << (8 * k);
  v3 ^= last, round(), round(), v0 ^= last;
  v2 ^= 0xff;
  round(), round(), round(), round();
  return v0 ^ v1 ^ v2 ^ v3;
}

TokenIndex::TokenIndex(store::TrialStore& store, std::string study) : store_(store), study_(std::move(study)) {
  std::random_device device;
  for (auto& k : key_) k = (static_cast<std::uint64_t>(device()) << 32) | device();
  index_new();
}

void TokenIndex::index_new() {
  std::lock_guard lock(reindex_mutex_);
  for (const auto& p : store_.participants(study_, indexed_seq_)) {
    add(p.token, p.id);
    indexed_seq_ = std::max(indexed_seq_, p.seq);
  }
}

void TokenIndex::add(const std::string& token, const std::string& participant) {
  std::unique_lock lock(mutex_);
  auto& bucket = tokens_[siphash24(key_, token)];
  for (const auto& [t, id] : bucket) {
    if (id == participant) return;
  }
  bucket.emplace_back(token, participant);
}

std::string TokenIndex::lookup(const std::string& token) const {
  std::shared_lock lock(mutex_);
  const auto it = tokens_.find(siphash24(key_, token));
  std::string found;
  if (it != tokens_.end()) {
    for (const auto& [t, id] : it->second) {
      if (tokens_equal(t, token)) found = id;
    }
  }
  return found;
}

std::string TokenIndex::find(const std::string& token) {
  std::string found = lookup(token);
  if (found.empty()) {
    index_new();  // another server process on the same database (PostgreSQL) may have enrolled them
    found = lookup(token);
  }
  return found;
}

}  // namespace tava::server

// The participants' bearer tokens of one study, in memory, and the comparisons of secrets. No database lookup
// takes a token: a keyed hash (SipHash-2-4 under a random key) picks the candidates, a comparison whose time
// depends on the lengths only decides, so the answer time does not tell a guesser how close a guess came.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tava/store/trial_store.hpp"

namespace tava::server {

// SipHash-2-4 (Aumasson & Bernstein, "SipHash: a fast short-input PRF", 2012) of `data` under the 128-bit key
// whose bytes 0–7 are `key[0]` and 8–15 are `key[1]`, little-endian.
std::uint64_t siphash24(const std::array<std::uint64_t, 2>& key, std::string_view data);

// 128 random bits from the system's random device, as 32 hex digits.
std::string random_token();
// Compares two tokens in a time that depends on their lengths only (not on where they differ).
bool tokens_equal(std::string_view a, std::string_view b);

class TokenIndex {
 public:
  // Indexes the study's stored participants.
  TokenIndex(store::TrialStore& store, std::string study);
  void add(const std::string& token, const std::string& participant);
  // The participant of `token`, or "" when none. When the token is not indexed, the participants enrolled
  // since the last look (by any server process on the database) are indexed first — all of them, whatever
  // the token, so the time does not depend on the guess; one indexed read when there are none.
  std::string find(const std::string& token);
  // The participant of `token` among those indexed already, or "" (no store read).
  [[nodiscard]] std::string indexed(const std::string& token) const { return lookup(token); }

 private:
  void index_new();
  std::string lookup(const std::string& token) const;

  store::TrialStore& store_;
  std::string study_;
  std::array<std::uint64_t, 2> key_{};
  mutable std::shared_mutex mutex_;
  std::unordered_map<std::uint64_t, std::vector<std::pair<std::string, std::string>>> tokens_;  // hash → (token, id)
  std::mutex reindex_mutex_;
  std::int64_t indexed_seq_ = 0;  // every participant up to this enrolment number is indexed
};

}  // namespace tava::server

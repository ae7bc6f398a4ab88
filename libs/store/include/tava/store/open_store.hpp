// Choosing the store from the --db string: a PostgreSQL URL (postgresql://USER@HOST:PORT/DB, or postgres://…)
// opens the PostgreSQL store, anything else is a SQLite file path.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tava/store/trial_store.hpp"

namespace tava::store {

// True for postgresql://… and postgres://… (libpq's URI forms).
inline bool is_postgres_url(const std::string& db) {
  return db.rfind("postgresql://", 0) == 0 || db.rfind("postgres://", 0) == 0;
}

// Connects to a PostgreSQL database given as a libpq URI and applies the numbered migrations of
// libs/store/sql/postgres/ it has not seen (under an advisory lock, so several servers may start at once).
// Several processes may share one database: every write is one transaction, committed before the call
// returns, and enrolment takes a transaction-scoped advisory lock, so concurrent enrolments from any number of
// processes see each other's Latin-square rows and never share a participant number.
// Throws StoreError when the server cannot be reached or the schema is newer than this build knows.
std::unique_ptr<TrialStore> open_postgres_store(const std::string& url);
std::unique_ptr<TrialStore> open_postgres_store(const std::string& url, Access access);

// open_postgres_store for a PostgreSQL URL, else open_sqlite_store.
std::unique_ptr<TrialStore> open_store(const std::string& db);
std::unique_ptr<TrialStore> open_store(const std::string& db, Access access);

// What SQLite's PRAGMA quick_check finds wrong in the file `db`, opened read-only (empty: nothing); a PostgreSQL
// URL: empty (PostgreSQL checks its own pages). StoreError when the file cannot be opened.
std::vector<std::string> integrity_problems(const std::string& db);

// The URL or path with any password replaced by "***" (for messages and logs).
std::string redacted(const std::string& db);

}  // namespace tava::store

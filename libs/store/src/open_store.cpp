// The store factory: the --db string chooses the backend (open_store.hpp).
#include "tava/store/open_store.hpp"

#include "tava/core/error.hpp"

namespace tava::store {

std::string redacted(const std::string& db) {
  if (!is_postgres_url(db)) return db;
  const auto scheme = db.find("://") + 3;
  const auto at = db.find('@', scheme);
  if (at == std::string::npos) return db;
  const auto colon = db.find(':', scheme);
  if (colon == std::string::npos || colon > at) return db;
  return db.substr(0, colon + 1) + "***" + db.substr(at);
}

#ifndef TAVA_WITH_POSTGRES
// Built with -DTAVA_POSTGRES=OFF: no libpqxx, so a PostgreSQL URL is refused by name.
std::unique_ptr<TrialStore> open_postgres_store(const std::string& url, Access) {
  throw InvalidInput(
      "--db: '" + redacted(url) +
      "' is a PostgreSQL database, and this tava was built without PostgreSQL (cmake -DTAVA_POSTGRES=ON)");
}
std::unique_ptr<TrialStore> open_postgres_store(const std::string& url) {
  return open_postgres_store(url, Access::read_write);
}
#endif

std::unique_ptr<TrialStore> open_store(const std::string& db) {
  return open_store(db, Access::read_write);
}

std::unique_ptr<TrialStore> open_store(const std::string& db, Access access) {
  if (is_postgres_url(db)) return open_postgres_store(db, access);
  return open_sqlite_store(db, access);
}

}  // namespace tava::store

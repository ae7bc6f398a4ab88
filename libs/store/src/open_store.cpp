// The store factory: the --db string chooses the backend (open_store.hpp).
#include "tava/store/open_store.hpp"

namespace tava::store {

std::unique_ptr<TrialStore> open_store(const std::string& db) {
  return open_store(db, Access::read_write);
}

std::unique_ptr<TrialStore> open_store(const std::string& db, Access access) {
  if (is_postgres_url(db)) return open_postgres_store(db, access);
  return open_sqlite_store(db, access);
}

}  // namespace tava::store

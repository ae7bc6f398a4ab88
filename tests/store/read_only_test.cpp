// open_store(db, Access::read_only), what `tava loadtest --db` checks the stored rows through: it reads what a
// read-write store wrote, refuses every write, creates and migrates nothing; and integrity_problems.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>

#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"
#include "temp_dir.hpp"
#include "test_database.hpp"

namespace fs = std::filesystem;
using namespace tava::store;
using tava::test::Backend;
using tava::test::TempDir;

namespace {

int first_row(const std::vector<int>&) {
  return 0;
}

NewParticipant someone(const std::string& token, const std::string& key) {
  NewParticipant p;
  p.study = "s";
  p.token = token;
  p.recruitment_key = key;
  p.progress = {"consent", 0, 0};
  return p;
}

class ReadOnlyStore : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
    db_ = std::make_unique<tava::test::TestDatabase>(GetParam(), folder_.path());
  }
  TempDir folder_{"tava-store-ro-test"};
  std::unique_ptr<tava::test::TestDatabase> db_;
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, ReadOnlyStore, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& backend) {
                           return std::string(tava::test::backend_name(backend.param));
                         });

TEST_P(ReadOnlyStore, ReadsWhatWasWrittenAndRefusesEveryWrite) {
  auto writer = open_store(db_->location());
  writer->register_study("s", "d");
  const auto p = writer->enroll(someone("t1", "a"), 2, first_row).participant;
  ASSERT_TRUE(writer->put_answer(p.id, "consent", "{\"accept\":true}", {{p.id, 0, "demographics", "age", "30"}},
                                 {"demographics", 0, 0}));

  auto reader = open_store(db_->location(), Access::read_only);
  const auto snapshot = reader->snapshot(p.id);
  ASSERT_TRUE(snapshot.has_value());
  EXPECT_EQ(snapshot->participant.token, "t1");
  EXPECT_EQ(snapshot->participant.progress, (Progress{"demographics", 0, 0}));
  EXPECT_EQ(reader->answer(p.id, "consent"), "{\"accept\":true}");
  EXPECT_EQ(reader->questionnaire_items(p.id).size(), 1U);
  ASSERT_EQ(reader->participants("s").size(), 1U);

  EXPECT_THROW(reader->enroll(someone("t2", "b"), 2, first_row), StoreError);
  EXPECT_THROW(reader->put_answer(p.id, "demographics", "{}", {}, {"instructions", 0, 0}), StoreError);
  EXPECT_THROW(reader->set_excluded(p.id, true), StoreError);
  EXPECT_THROW(reader->register_study("other", "d"), StoreError);
  // Nothing of the refused writes was stored.
  EXPECT_EQ(writer->participants("s").size(), 1U);
  EXPECT_FALSE(writer->answer(p.id, "demographics").has_value());
  EXPECT_FALSE(writer->participant(p.id)->excluded);
  // The writer goes on beside the reader.
  EXPECT_TRUE(writer->put_answer(p.id, "demographics", "{}", {}, {"instructions", 0, 0}));
  EXPECT_EQ(reader->participant(p.id)->progress.step, "instructions");
}

TEST(ReadOnlySqliteStore, CreatesNoFileAndMigratesNothing) {
  TempDir folder("tava-store-ro-test");
  const std::string missing = (folder / "missing.db").string();
  EXPECT_THROW(open_sqlite_store(missing, Access::read_only), StoreError);
  EXPECT_FALSE(fs::exists(missing));

  const std::string path = (folder / "old.db").string();
  open_sqlite_store(path)->register_study("s", "d");
  const auto exec = [&](const std::string& sql) {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
    sqlite3_close(raw);
  };
  const std::string last = std::to_string(schema_version());
  exec("UPDATE schema_migrations SET version = " + last + " - 1000 WHERE version = " + last);
  // A database a migration behind: read-only cannot migrate it.
  EXPECT_THROW(open_store(path, Access::read_only), StoreError);
  exec("UPDATE schema_migrations SET version = " + last + " WHERE version = " + last + " - 1000");
  EXPECT_NO_THROW(open_store(path, Access::read_only));
  exec("INSERT INTO schema_migrations VALUES (99, '099_future.sql', 'now')");
  EXPECT_THROW(open_store(path, Access::read_only), StoreError);
}

TEST(IntegrityProblems, NoneInAGoodFileNoneLookedForInPostgreSql) {
  TempDir folder("tava-store-ro-test");
  const std::string path = (folder / "good.db").string();
  {
    auto store = open_sqlite_store(path);
    store->register_study("s", "d");
    store->enroll(someone("t1", "a"), 2, first_row);
  }
  EXPECT_TRUE(integrity_problems(path).empty());
  EXPECT_THROW(integrity_problems((folder / "missing.db").string()), StoreError);
  EXPECT_TRUE(integrity_problems("postgresql://nobody@127.0.0.1:1/none").empty());
}

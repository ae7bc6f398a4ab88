// The load tester's database check (libs/loadtest check_database), through a TrialStore opened read-only on each
// backend: the ledger of what was acknowledged against the stored rows — exactly those pass; a lost, changed or
// extra row is a problem.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "tava/loadtest/loadtest.hpp"
#include "tava/store/open_store.hpp"

using namespace harness;
using tava::server::load::Ledger;

namespace {

class LoadtestCheck : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
    dir_ = std::make_unique<TempDir>(GetParam());
    auto store = tava::store::open_store(dir_->db());
    store->register_study(study_.name, "definition");
    tava::store::NewParticipant np;
    np.study = study_.name, np.token = "token-1", np.recruitment_key = "lt-1", np.progress = {"consent", 0, 0};
    const auto p = store->enroll(np, 2, [](const std::vector<int>&) { return 0; }).participant;
    ASSERT_TRUE(store->put_answer(p.id, "consent", "{}", {}, {"demographics", 0, 0}));
    ASSERT_TRUE(store->start_mission({p.id, 1, "trust-seeking", 7, 0.25, 0.5, "", {}},
                                     {{p.id, 1, "preference", "health", "0.25"}}, {"site", 1, 1}));
    ASSERT_TRUE(store->put_choice({p.id, 1, 1, 0.3, 1, 1, 0, 800.0, std::nullopt, ""}, {"trust", 1, 1}));
    ASSERT_TRUE(store->put_trust_report(p.id, 1, 1, 0.625, "{}", std::nullopt, {"site", 1, 2}));
    ASSERT_TRUE(store->put_choice({p.id, 1, 2, 0.4, 0, 0, 1, 900.0, std::nullopt, ""}, {"trust", 1, 2}));
    // What the server acknowledged for those rows.
    ledger_.pid = "LT-1", ledger_.id = p.id, ledger_.token = "token-1", ledger_.enrolled = true;
    ledger_.answers = {"consent"};
    ledger_.missions[1] = {0.25, 0.5};
    ledger_.items["start-1"] = 1;  // the preference slider
    ledger_.trials[{1, 1}] = {1, 0.625};
    ledger_.trials[{1, 2}] = {0, std::nullopt};
    ledger_.step = "trust", ledger_.mission = 1, ledger_.site = 2;
  }
  [[nodiscard]] tava::server::load::Check check(const Ledger& ledger) const {
    return tava::server::load::check_database(dir_->db(), study_, {ledger});
  }

  tava::study::Study study_ = short_study();
  std::unique_ptr<TempDir> dir_;
  Ledger ledger_;
};

INSTANTIATE_TEST_SUITE_P(Backends, LoadtestCheck, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& backend) {
                           return std::string(tava::test::backend_name(backend.param));
                         });

}  // namespace

TEST_P(LoadtestCheck, ExactlyTheAcknowledgedRowsPass) {
  const auto c = check(ledger_);
  EXPECT_TRUE(c.ok()) << (c.problems.empty() ? "" : c.problems[0]);
  EXPECT_EQ(c.participants, 1);
  EXPECT_EQ(c.trials, 2);
  EXPECT_EQ(c.reports, 1);
  EXPECT_EQ(c.missions, 1);
  EXPECT_EQ(c.items, 1);
}

TEST_P(LoadtestCheck, ALostChangedOrExtraRowIsAProblem) {
  const auto problem = [&](const Ledger& l, const std::string& expected) {
    const auto c = check(l);
    ASSERT_EQ(c.problems.size(), 1U) << expected;
    EXPECT_NE(c.problems[0].find(expected), std::string::npos) << c.problems[0];
  };
  Ledger lost = ledger_;
  lost.trials[{1, 3}] = {1, std::nullopt};
  problem(lost, "mission 1 site 3: acknowledged but LOST");
  Ledger changed = ledger_;
  changed.trials[{1, 1}].trust_report = 0.75;
  problem(changed, "stored trust report differs");
  Ledger extra = ledger_;
  extra.trials.erase({1, 2});
  problem(extra, "mission 1 site 2: stored but never acknowledged");
  Ledger answers = ledger_;
  answers.answers.insert("instructions");
  problem(answers, "stored answers differ");
  Ledger step = ledger_;
  step.site = 3;
  problem(step, "stored at trust 1/2, acknowledged trust 1/3");
  Ledger other = ledger_;
  other.id = "p09999";
  problem(other, "participant rows for its recruitment id");
}

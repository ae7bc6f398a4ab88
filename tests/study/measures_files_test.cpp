// The measures of Table 1 (libs/study measures.hpp) and the one writer of output files (files.hpp): atomic
// replacement, nothing visible before commit, and a failed write is an I/O error (exit 74), never bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/study/files.hpp"
#include "tava/study/measures.hpp"
#include "temp_dir.hpp"

namespace {

using namespace tava;
namespace fs = std::filesystem;
using tava::test::TempDir;

TEST(Measures, Table1OrderAndTheSimulatedOnes) {
  std::vector<std::string> columns;
  for (const auto& m : study::table1_measures()) columns.emplace_back(m.column);
  EXPECT_EQ(columns, (std::vector<std::string>{"average_trust", "end_trust", "muir_trust", "agreements",
                                               "reliance_intentions", "workload", "performance"}));
  EXPECT_EQ(study::simulated_measures(),
            (std::vector<std::string>{"average_trust", "end_trust", "agreements", "performance"}));
  study::MissionRow row;
  row.average_trust = 0.6, row.end_trust = 0.7, row.agreements = 31, row.performance = 12.5, row.workload = 40.0;
  EXPECT_EQ(study::measure("average_trust").value(row), 0.6);
  EXPECT_EQ(study::measure("end_trust").value(row), 0.7);
  EXPECT_EQ(study::measure("agreements").value(row), 31.0);
  EXPECT_EQ(study::measure("performance").value(row), 12.5);
  EXPECT_EQ(study::measure("workload").value(row), 40.0);
  EXPECT_FALSE(study::measure("muir_trust").value(row).has_value());
  EXPECT_EQ(study::measure("muir_trust").label, "Muir trust (0–100)");
  EXPECT_THROW((void)study::measure("health"), InvalidInput);
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Files, AtomicWriteReplacesTheFileAndLeavesNoTemporaryFile) {
  TempDir dir;
  study::write_file_atomic(dir / "a.csv", "first\n");
  EXPECT_EQ(read(dir / "a.csv"), "first\n");
  const std::string big(200000, 'x');  // beyond the write buffer
  study::write_file_atomic(dir / "a.csv", big);
  EXPECT_EQ(read(dir / "a.csv"), big);
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(Files, AnUncommittedFileLeavesTheOldContents) {
  TempDir dir;
  study::write_file_atomic(dir / "missions.csv", "old\n");
  {
    study::AtomicFile f(dir / "missions.csv");
    f.write("half of the new");
  }  // e.g. an exception before commit()
  EXPECT_EQ(read(dir / "missions.csv"), "old\n");
  EXPECT_EQ(dir.entries(), 1u);
  study::AtomicFile f(dir / "missions.csv");
  f.write("new ");
  f.write("rows\n");
  EXPECT_EQ(read(dir / "missions.csv"), "old\n") << "nothing visible before commit()";
  f.commit();
  EXPECT_EQ(read(dir / "missions.csv"), "new rows\n");
  EXPECT_THROW(f.write("more"), StateError);
}

TEST(Files, AFailedWriteIsAnIoErrorExit74NeverBadInput) {
  TempDir dir;
  try {
    study::write_file_atomic(dir / "no-such-folder" / "table1.csv", "x");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), 74);
    EXPECT_EQ(e.exit_code(), static_cast<int>(ExitCode::io));
    EXPECT_NE(std::string(e.what()).find("no-such-folder/table1.csv"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "file") << "a file, not a folder";
  try {
    study::create_folder(dir / "file" / "sub");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), 74);
    EXPECT_NE(std::string(e.what()).find("cannot create the folder"), std::string::npos) << e.what();
  }
  if (::geteuid() != 0) {  // root writes anywhere
    fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(study::write_file_atomic(dir / "x.csv", "x"), IoError);
    fs::permissions(dir.path(), fs::perms::owner_all);
  }
}

}  // namespace

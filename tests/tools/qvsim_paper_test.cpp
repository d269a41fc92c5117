// `qvsim paper --quick`, run as the real binary: summary.md has a row per method and shows what the
// physics says must happen (the VI keeps energy to round-off, default-tolerance RK45 does not,
// explicit RK4 blows up on the stiff damper), plots are made or their absence is explained.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

::testing::AssertionResult has_substr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "the text does not contain '" << part << "'";
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> cells;
  std::stringstream ss(row);
  std::string cell;
  std::getline(ss, cell, '|');  // before the first '|'
  while (std::getline(ss, cell, '|')) {
    const std::size_t b = cell.find_first_not_of(' ');
    const std::size_t e = cell.find_last_not_of(' ');
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return cells;
}

// The first markdown table after `heading`: header cells -> column index, and rows keyed by
// their first `key_columns` cells joined with '/'.
struct Table final {
  std::map<std::string, std::size_t> column;
  std::map<std::string, std::vector<std::string>> rows;
};

Table table_after(const std::string& md, const std::string& heading, int key_columns) {
  Table t;
  std::stringstream ss(md.substr(md.find(heading)));
  std::string line;
  bool in_table = false;
  while (std::getline(ss, line)) {
    if (line.rfind("|", 0) != 0) {
      if (in_table) {
        break;
      }
      continue;
    }
    const std::vector<std::string> cells = cells_of(line);
    if (!in_table) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        t.column[cells[i]] = i;
      }
      in_table = true;
    } else if (line.rfind("|---", 0) != 0) {
      std::string key = cells[0];
      for (int k = 1; k < key_columns; ++k) {
        key += "/" + cells[static_cast<std::size_t>(k)];
      }
      t.rows[key] = cells;
    }
  }
  return t;
}

class QvsimPaper : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir_template[] = "/tmp/qvsim_paper_test_XXXXXX";
    ASSERT_NE(mkdtemp(dir_template), nullptr);
    dir_ = dir_template;
  }
  void TearDown() override { fs::remove_all(dir_); }

  int qvsim(const std::string& args) const {
    const std::string cmd = std::string("'") + QVSIM_BINARY + "' " + args + " >'" + (dir_ / "stdout").string() +
                            "' 2>'" + (dir_ / "stderr").string() + "'";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path dir_;
};

TEST_F(QvsimPaper, QuickRunSummaryShowsThePhysics) {
  const fs::path out = dir_ / "paper";
  ASSERT_EQ(qvsim("paper --quick --out '" + out.string() + "'"), 0) << slurp(dir_ / "stderr");
  ASSERT_TRUE(fs::exists(out / "summary.md"));
  const std::string md = slurp(out / "summary.md");

  const Table a = table_after(md, "## (A)", 1);
  ASSERT_TRUE(a.column.count("max rel. energy error"));
  const std::size_t energy = a.column.at("max rel. energy error");
  const std::size_t steps = a.column.at("steps");
  for (const char* method : {"vi", "rk4", "midpoint", "rk45"}) {
    ASSERT_TRUE(a.rows.count(method)) << "no (A) row for " << method;
    EXPECT_TRUE(fs::exists(out / (std::string("A_") + method + ".csv"))) << method;
  }
  auto value = [&](const char* method, std::size_t col) { return std::stod(a.rows.at(method).at(col)); };
  EXPECT_EQ(value("vi", steps), 1e5);
  EXPECT_LT(value("vi", energy), 1e-9);        // symplectic, exact energy for the free body: round-off
  EXPECT_LT(value("midpoint", energy), 1e-9);  // quadratic invariant
  EXPECT_GT(value("rk4", energy), 1e-4);       // explicit: secular energy loss over 2e4 s
  EXPECT_GT(value("rk45", energy), 1e-1);      // rtol 1e-3 over 2e4 s: the energy runs away
  EXPECT_LT(std::stod(a.rows.at("vi").at(a.column.at("max rel. h drift ‖h−h0‖/‖h0‖"))), 1e-9);

  const Table b = table_after(md, "## (B)", 2);
  const std::size_t outcome = b.column.at("outcome");
  for (const char* c : {"0.1", "1", "10", "100"}) {
    for (const char* method : {"ref", "vi", "rk45", "rk4", "midpoint"}) {
      ASSERT_TRUE(b.rows.count(std::string(c) + "/" + method)) << "no (B) row for C = " << c << ", " << method;
    }
    EXPECT_EQ(b.rows.at(std::string(c) + "/vi").at(outcome), "completed") << c;
  }
  // Explicit RK4 at h = 0.3 is stable only for C ≲ 1.5 (hλ ≈ 2.8 with λ ≈ 6C).
  EXPECT_EQ(b.rows.at("1/rk4").at(outcome), "completed");
  EXPECT_TRUE(has_substr(b.rows.at("10/rk4").at(outcome), "unstable"));
  EXPECT_TRUE(has_substr(b.rows.at("100/rk4").at(outcome), "unstable"));

  EXPECT_TRUE(has_substr(md, "spec (numpy reference)"));
  EXPECT_TRUE(has_substr(md, "qvsim (measured)"));

  // Plots need Debian's python3-matplotlib; without it the summary must say why they are missing.
  const bool have_matplotlib = std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
  if (have_matplotlib) {
    for (const char* png : {"A_energy_error.png", "A_momentum.png", "A_omega.png", "B_energy.png"}) {
      EXPECT_TRUE(fs::exists(out / png)) << png;
    }
  } else {
    EXPECT_TRUE(has_substr(md, "plots skipped"));
  }
}

TEST_F(QvsimPaper, RequiresAnOutputDirectory) {
  EXPECT_EQ(qvsim("paper --quick"), 2);
  EXPECT_TRUE(has_substr(slurp(dir_ / "stderr"), "--out: required"));
}

}  // namespace

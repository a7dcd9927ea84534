#include "visnav/io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include "visnav/core/error.hpp"
#include "visnav/io/json_io.hpp"

#include "../support/temp_dir_test.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

class CsvTest : public test::TempDirTest {
 protected:
  CsvTest() : TempDirTest("visnav_io_csv_") {}
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST_F(CsvTest, DoublesRoundTripExactly) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1), e(-300, 300);
  std::vector<std::vector<double>> rows;
  rows.push_back({0.1, 1.0 / 3.0, -0.0});
  rows.push_back({std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::denorm_min()});
  rows.push_back({std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()});
  for (int i = 0; i < 200; ++i)
    rows.push_back({u(rng), u(rng) * std::pow(10.0, e(rng)), 1e6 * u(rng)});
  {
    CsvWriter w(file("a.csv"), {"t", "x,quoted", "y"});
    for (const auto& r : rows) w.row(r);
    EXPECT_EQ(w.rows_written(), rows.size());
  }
  const CsvTable table = read_csv(file("a.csv"));
  ASSERT_EQ(table.header, (std::vector<std::string>{"t", "x,quoted", "y"}));
  ASSERT_EQ(table.rows.size(), rows.size());
  const std::vector<std::string> names = {"t", "x,quoted", "y"};
  for (std::size_t c = 0; c < 3; ++c) {
    const auto col = table.numbers(names[c]);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (std::isnan(rows[r][c])) {
        EXPECT_TRUE(std::isnan(col[r]));
        EXPECT_EQ(table.rows[r][c], "nan");
      } else {
        EXPECT_TRUE(same_bits(col[r], rows[r][c])) << table.rows[r][c];
      }
    }
  }
}

TEST_F(CsvTest, MixedCellsAndQuoting) {
  {
    CsvWriter w(file("b.csv"), {"step", "phase", "value"});
    w.row(std::vector<CsvCell>{std::int64_t{1}, std::string("rotate, then go"), 0.5});
    w.row(std::vector<CsvCell>{std::int64_t{2}, std::string("say \"hi\"\nnext line"), 1.5});
    w.close();
    w.close();  // idempotent
  }
  const std::string text = read_file_bytes(file("b.csv"));
  EXPECT_EQ(text.substr(0, text.find('\n')), "step,phase,value");
  const CsvTable t = read_csv(file("b.csv"));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][1], "rotate, then go");
  EXPECT_EQ(t.rows[1][1], "say \"hi\"\nnext line");
  EXPECT_EQ(t.rows[1][0], "2");
  EXPECT_EQ(t.numbers("value"), (std::vector<double>{0.5, 1.5}));
  EXPECT_THROW(t.column("missing"), visnav::Error);
}

TEST_F(CsvTest, ErrorsNameTheProblem) {
  CsvWriter w(file("c.csv"), {"a", "b"});
  EXPECT_THROW(w.row(std::vector<double>{1.0}), visnav::Error);
  EXPECT_THROW(w.row(std::vector<CsvCell>{1.0, 2.0, 3.0}), visnav::Error);
  EXPECT_THROW(CsvWriter(file("missing/c.csv"), {"a"}), visnav::Error);
  EXPECT_THROW(CsvWriter(file("d.csv"), {}), visnav::Error);
  EXPECT_THROW(read_csv(file("nope.csv")), visnav::Error);
  write_text_file_atomic(file("ragged.csv"), "a,b\n1,2\n3\n");
  try {
    read_csv(file("ragged.csv"));
    FAIL() << "ragged CSV accepted";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_double("1.5x"), visnav::Error);
  EXPECT_TRUE(std::isnan(parse_double("")));
}

TEST(FormatDouble, NonFiniteSpelling) {
  EXPECT_EQ(format_double(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_double(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_double(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(parse_double(format_double(-2.5e-10)), -2.5e-10);
}

}  // namespace
}  // namespace visnav::io

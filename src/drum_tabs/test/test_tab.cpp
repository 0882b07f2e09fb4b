#include "drum_tabs/tab.h"

#include <gtest/gtest.h>

using drum_tabs::Mark;
using drum_tabs::parseTab;
using drum_tabs::TabError;

namespace
{
const drum_description::Kit& kit()
{
  static const auto k = drum_description::Kit::fromFile(std::string(DRUM_DESCRIPTION_DIR) + "/config/kit.yaml");
  return k;
}

const char* kHeader = "title: t\ntempo: 120\ngrid: 2\n";

std::string errorOf(const std::string& text)
{
  try
  {
    parseTab(text, "tabs/x.tab", kit());
  }
  catch (const TabError& e)
  {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(Tab, ParsesTheTwoBarFixture)
{
  const auto tab = drum_tabs::parseTabFile(std::string(FIXTURES) + "/two_bars.tab", kit());
  EXPECT_EQ(tab.title, "Two bars");
  EXPECT_DOUBLE_EQ(tab.tempo, 120.0);
  EXPECT_EQ(tab.grid, 2);
  EXPECT_DOUBLE_EQ(tab.lead_in, 0.5);
  EXPECT_EQ(tab.cells, 12u);
  EXPECT_DOUBLE_EQ(tab.cellDuration(), 0.25);
  EXPECT_DOUBLE_EQ(tab.duration(), 0.5 + 12 * 0.25);
  ASSERT_EQ(tab.beats.size(), 10u);
  // cell 0: accented hi-hat
  EXPECT_EQ(tab.beats[0].drum, "HH");
  EXPECT_EQ(tab.beats[0].stick, "left");
  EXPECT_EQ(tab.beats[0].mark, Mark::Accent);
  EXPECT_FLOAT_EQ(tab.beats[0].velocity, 1.0f);
  EXPECT_DOUBLE_EQ(tab.beats[0].time, 0.5);
  // cell 2: hi-hat and snare together, in row order
  EXPECT_EQ(tab.beats[1].drum, "HH");
  EXPECT_EQ(tab.beats[2].drum, "SD");
  EXPECT_EQ(tab.beats[2].stick, "right");
  EXPECT_DOUBLE_EQ(tab.beats[2].time, 1.0);
  // cell 4: the ghost note on the snare
  EXPECT_EQ(tab.beats[4].drum, "SD");
  EXPECT_EQ(tab.beats[4].mark, Mark::Ghost);
  EXPECT_EQ(tab.beats[4].line, 8);
  EXPECT_EQ(tab.beats[4].column, 9);
  // the second block follows the first: its tom is cell 8 + 3
  EXPECT_EQ(tab.beats.back().drum, "T1");
  EXPECT_EQ(tab.beats.back().cell, 11u);
  EXPECT_DOUBLE_EQ(tab.beats.back().time, 0.5 + 11 * 0.25);
  for (std::size_t i = 1; i < tab.beats.size(); ++i)
    EXPECT_LE(tab.beats[i - 1].time, tab.beats[i].time);
}

TEST(Tab, EveryCellKind)
{
  const auto tab = parseTab(std::string(kHeader) + "SD|-xoXOg|\n", "t", kit());
  ASSERT_EQ(tab.beats.size(), 5u);
  const Mark expected[] = { Mark::Normal, Mark::Normal, Mark::Accent, Mark::Accent, Mark::Ghost };
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(tab.beats[i].mark, expected[i]) << i;
  EXPECT_LT(drum_tabs::velocityOf(Mark::Ghost), drum_tabs::velocityOf(Mark::Normal));
  EXPECT_LT(drum_tabs::velocityOf(Mark::Normal), drum_tabs::velocityOf(Mark::Accent));
  EXPECT_DOUBLE_EQ(tab.lead_in, 1.0);  // the default
}

TEST(Tab, ErrorsNameLineAndColumn)
{
  const std::string h = kHeader;  // three lines
  EXPECT_EQ(errorOf(h + "\nSD|--q-|\n"), "tabs/x.tab:5:6: unknown cell 'q' (- rest, x/o hit, X/O accent, g ghost)");
  EXPECT_EQ(errorOf(h + "BD|x---|\n"), "tabs/x.tab:4:1: unknown instrument 'BD' (the kit has SD HH CC RC T1 T2)");
  EXPECT_EQ(errorOf(h + "HH|x-x-|\nSD|x-|\n"),
            "tabs/x.tab:5:1: rows of a block differ in length ('HH' on line 4 has 4 cells, 'SD' has 2)");
  EXPECT_EQ(errorOf("tempo: 0\ngrid: 4\nSD|x|\n"),
            "tabs/x.tab:1:8: impossible tempo 0 (quarter notes per minute, 0 < tempo <= 400)");
  EXPECT_EQ(errorOf("tempo: fast\n"), "tabs/x.tab:1:8: 'tempo' must be a number, got 'fast'");
  EXPECT_EQ(errorOf("tempo: 100\ngrid: 2.5\n"),
            "tabs/x.tab:2:7: grid must be a whole number of cells per quarter note, 1..32, got 2.5");
  EXPECT_EQ(errorOf("tempo: 100\ngrid: 4\nswing: 1\n"),
            "tabs/x.tab:3:1: unknown header 'swing' (title tempo grid lead_in)");
  EXPECT_EQ(errorOf("grid: 4\nSD|x|\n"), "tabs/x.tab:1:1: no 'tempo:' header");
  EXPECT_EQ(errorOf(h), "tabs/x.tab:3:1: no drum rows (a row looks like 'HH|x-x-x-x-|')");
  EXPECT_EQ(errorOf(h + "SD|x-|\ntempo: 90\n"), "tabs/x.tab:5:1: header lines must come before the first drum row");
  EXPECT_EQ(errorOf(h + "SD|x-|\nSD|-x|\n"), "tabs/x.tab:5:1: 'SD' appears twice in one block (first on line 4)");
  EXPECT_EQ(errorOf(h + "hello\n"), "tabs/x.tab:4:1: expected 'key: value' or a drum row like 'HH|x-x-|'");
  EXPECT_EQ(errorOf(h + "HH|x-|\nT1|x-|\n"), "tabs/x.tab:5:4: the left stick cannot play HH and T1 at once (cell 0)");
  EXPECT_EQ(errorOf(h + "SD||\n"), "tabs/x.tab:4:3: drum row 'SD' has no cells");
}

TEST(Tab, CommentsAndBarsDoNotCount)
{
  const auto tab =
      parseTab(std::string(kHeader) + "SD|x-|-x|  # two bars\n# a comment inside the block\nRC|--|x-|\n", "t", kit());
  EXPECT_EQ(tab.cells, 4u);
  ASSERT_EQ(tab.beats.size(), 3u);
  EXPECT_EQ(tab.beats[1].drum, "RC");
  EXPECT_EQ(tab.beats[1].cell, 2u);
  EXPECT_EQ(tab.beats[2].cell, 3u);
}

TEST(Tab, MissingFileIsReported)
{
  EXPECT_THROW(drum_tabs::parseTabFile("/nonexistent.tab", kit()), TabError);
}

#include "drum_tabs/tab.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace drum_tabs
{

float velocityOf(Mark mark)
{
  switch (mark)
  {
    case Mark::Ghost:
      return 0.3f;
    case Mark::Accent:
      return 1.0f;
    default:
      return 0.7f;
  }
}

const char* nameOf(Mark mark)
{
  switch (mark)
  {
    case Mark::Ghost:
      return "ghost";
    case Mark::Accent:
      return "accent";
    default:
      return "normal";
  }
}

namespace
{

constexpr double kMaxTempo = 400.0;
constexpr int kMaxGrid = 32;

struct Row
{
  std::string drum;
  int line = 0;
  int code_column = 0;
  std::vector<std::pair<char, int>> cells;  // cell character and its column
};

std::string trim(const std::string& s)
{
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos)
    return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

class TabReader
{
public:
  TabReader(std::string source, const drum_description::Kit& kit) : kit_(kit) { tab_.source = std::move(source); }

  Tab read(const std::string& text)
  {
    std::istringstream in(text);
    std::string raw;
    int line = 0;
    while (std::getline(in, raw))
      readLine(raw, ++line);
    closeBlock();
    if (tab_.tempo == 0.0)
      fail(1, 1, "no 'tempo:' header");
    if (tab_.grid == 0)
      fail(1, 1, "no 'grid:' header");
    if (tab_.cells == 0)
      fail(line, 1, "no drum rows (a row looks like 'HH|x-x-x-x-|')");
    timeBeats();
    return tab_;
  }

private:
  [[noreturn]] void fail(int line, int column, const std::string& message) const
  {
    throw TabError(tab_.source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message);
  }

  void readLine(const std::string& raw, int line)
  {
    const std::string content = raw.substr(0, raw.find('#'));
    if (trim(content).empty())
    {
      if (trim(raw).empty())
        closeBlock();  // a blank line ends a block; a comment line does not
      return;
    }
    const auto bar = content.find('|');
    const auto colon = content.find(':');
    if (bar != std::string::npos && (colon == std::string::npos || bar < colon))
      readRow(content, line, bar);
    else if (colon != std::string::npos)
      readHeader(content, line, colon);
    else
      fail(line, static_cast<int>(content.find_first_not_of(" \t")) + 1,
           "expected 'key: value' or a drum row like 'HH|x-x-|'");
  }

  void readHeader(const std::string& content, int line, std::size_t colon)
  {
    if (!block_.empty() || tab_.cells > 0)
      fail(line, 1, "header lines must come before the first drum row");
    const std::string key = trim(content.substr(0, colon));
    const std::string value = trim(content.substr(colon + 1));
    const int value_column = static_cast<int>(content.find_first_not_of(" \t", colon + 1)) + 1;
    if (key == "title")
      tab_.title = value;
    else if (key == "tempo")
    {
      tab_.tempo = number(value, line, value_column, key);
      if (tab_.tempo <= 0.0 || tab_.tempo > kMaxTempo)
        fail(line, value_column, "impossible tempo " + value + " (quarter notes per minute, 0 < tempo <= 400)");
    }
    else if (key == "grid")
    {
      const double grid = number(value, line, value_column, key);
      if (grid != std::floor(grid) || grid < 1 || grid > kMaxGrid)
        fail(line, value_column, "grid must be a whole number of cells per quarter note, 1..32, got " + value);
      tab_.grid = static_cast<int>(grid);
    }
    else if (key == "lead_in")
    {
      tab_.lead_in = number(value, line, value_column, key);
      if (tab_.lead_in < 0.0)
        fail(line, value_column, "lead_in must not be negative");
    }
    else
      fail(line, static_cast<int>(content.find_first_not_of(" \t")) + 1,
           "unknown header '" + key + "' (title tempo grid lead_in)");
  }

  double number(const std::string& value, int line, int column, const std::string& key) const
  {
    try
    {
      std::size_t used = 0;
      const double v = std::stod(value, &used);
      if (used == value.size() && std::isfinite(v))
        return v;
    }
    catch (const std::exception&)
    {
    }
    fail(line, column, "'" + key + "' must be a number, got '" + value + "'");
  }

  void readRow(const std::string& content, int line, std::size_t bar)
  {
    Row row;
    row.line = line;
    row.drum = trim(content.substr(0, bar));
    row.code_column = static_cast<int>(content.find_first_not_of(" \t")) + 1;
    if (row.drum.empty())
      fail(line, static_cast<int>(bar) + 1, "a drum row needs its instrument code before the first '|'");
    if (!kit_.find(row.drum))
      fail(line, row.code_column, "unknown instrument '" + row.drum + "' (the kit has " + kit_.codeList() + ")");
    for (const Row& other : block_)
      if (other.drum == row.drum)
        fail(line, row.code_column,
             "'" + row.drum + "' appears twice in one block (first on line " + std::to_string(other.line) + ")");
    const std::size_t end = content.find_last_not_of(" \t\r");
    for (std::size_t i = bar + 1; i <= end; ++i)
    {
      const char c = content[i];
      if (c == '|')
        continue;
      if (std::string("-xoXOg").find(c) == std::string::npos)
        fail(line, static_cast<int>(i) + 1,
             std::string("unknown cell '") + c + "' (- rest, x/o hit, X/O accent, g ghost)");
      row.cells.emplace_back(c, static_cast<int>(i) + 1);
    }
    if (row.cells.empty())
      fail(line, static_cast<int>(bar) + 1, "drum row '" + row.drum + "' has no cells");
    if (!block_.empty() && row.cells.size() != block_.front().cells.size())
      fail(line, row.code_column,
           "rows of a block differ in length ('" + block_.front().drum + "' on line " +
               std::to_string(block_.front().line) + " has " + std::to_string(block_.front().cells.size()) +
               " cells, '" + row.drum + "' has " + std::to_string(row.cells.size()) + ")");
    block_.push_back(std::move(row));
  }

  void closeBlock()
  {
    if (block_.empty())
      return;
    for (std::size_t k = 0; k < block_.front().cells.size(); ++k)
      for (const Row& row : block_)
      {
        const auto [c, column] = row.cells[k];
        if (c == '-')
          continue;
        TabBeat beat;
        beat.cell = tab_.cells + k;
        beat.drum = row.drum;
        beat.stick = kit_.find(row.drum)->stick;
        beat.mark = c == 'g' ? Mark::Ghost : (c == 'X' || c == 'O') ? Mark::Accent : Mark::Normal;
        beat.velocity = velocityOf(beat.mark);
        beat.line = row.line;
        beat.column = column;
        checkOneDrumPerStick(beat);
        tab_.beats.push_back(beat);
      }
    tab_.cells += block_.front().cells.size();
    block_.clear();
  }

  // One stick cannot strike two drums in the same cell.
  void checkOneDrumPerStick(const TabBeat& beat) const
  {
    for (auto it = tab_.beats.rbegin(); it != tab_.beats.rend() && it->cell == beat.cell; ++it)
      if (it->stick == beat.stick)
        fail(beat.line, beat.column,
             "the " + beat.stick + " stick cannot play " + it->drum + " and " + beat.drum + " at once (cell " +
                 std::to_string(beat.cell) + ")");
  }

  void timeBeats()
  {
    for (TabBeat& beat : tab_.beats)
      beat.time = tab_.timeOfCell(beat.cell);
  }

  const drum_description::Kit& kit_;
  Tab tab_;
  std::vector<Row> block_;
};

}  // namespace

Tab parseTab(const std::string& text, const std::string& source, const drum_description::Kit& kit)
{
  return TabReader(source, kit).read(text);
}

Tab parseTabFile(const std::string& path, const drum_description::Kit& kit)
{
  std::ifstream in(path);
  if (!in)
    throw TabError(path + ": cannot open the tab");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseTab(buffer.str(), path, kit);
}

}  // namespace drum_tabs

// The drum tab format of docs/contract.md (tabs/*.tab), parsed into timed beats. ROS-free.
#pragma once

#include "drum_description/error.h"
#include "drum_description/kit.h"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_tabs
{

// A problem in a tab; what() reads "FILE:LINE:COLUMN: message".
using TabError = drum_description::Error<struct TabErrorTag>;

enum class Mark
{
  Ghost,
  Normal,
  Accent
};

// Loudness 0..1 the planner and synth use for a mark (constant per mark, as in the paper).
float velocityOf(Mark mark);
const char* nameOf(Mark mark);

// The downward stick-tip speed at impact that the planner aims for at a loudness (0..1), so that the
// synth can render a tab's ideal audio (synth_score) with the impacts the robot will produce.
// 0.4 m/s for an accent: within joint_limits.yaml's accelerations the arm turns the tip around at the
// surface at only 4-7 m/s^2, so the planned tip dips v^2/2a below the surface after each beat (the drum
// stops the real one there): 1-2 mm for a ghost, 6-9 mm for a normal hit, 12-18 mm for an accent. Faster
// strikes would press deeper and longer and make every stroke slower (drum_tab limits prints both).
constexpr double kFullStrikeSpeed = 0.4;  // m/s, an accent
inline double impactSpeedOf(float velocity)
{
  return kFullStrikeSpeed * velocity;
}

struct TabBeat
{
  double time = 0.0;     // seconds after the trial starts
  std::size_t cell = 0;  // index of the cell, counted over all blocks
  std::string drum;      // kit code
  std::string stick;     // left | right, from the kit
  Mark mark = Mark::Normal;
  float velocity = 0.0f;
  int line = 0;  // where the cell is in the file, for error messages
  int column = 0;
};

struct Tab
{
  std::string source;
  std::string title;
  double tempo = 0.0;          // quarter notes per minute
  int grid = 0;                // cells per quarter note
  double lead_in = 1.0;        // seconds before the first cell
  std::size_t cells = 0;       // cells over all blocks
  std::vector<TabBeat> beats;  // in time order; at one time, in the order of the rows

  double cellDuration() const { return 60.0 / (tempo * grid); }
  double timeOfCell(std::size_t k) const { return lead_in + static_cast<double>(k) * cellDuration(); }
  // From the trial start to the end of the last cell.
  double duration() const { return timeOfCell(cells); }
};

// `source` names the text in error messages. Drums must exist in `kit`.
Tab parseTab(const std::string& text, const std::string& source, const drum_description::Kit& kit);
Tab parseTabFile(const std::string& path, const drum_description::Kit& kit);

}  // namespace drum_tabs

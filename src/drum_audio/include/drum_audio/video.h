// A trial as a video, ROS-free: the head-camera frames on their own time grid, the audio window under them (the
// first frame's stamp and the first audio sample line up), nearest-neighbour upscaling, a strip of hit labels, and
// an H.264/AAC MP4 written by Debian's ffmpeg through a pipe (never a hand-written container).
#pragma once

#include <sys/types.h>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace drum_audio
{

// Frames at their own rate: the period is the most common spacing of the stamps; slot k of the video shows sim
// time first_ns + k * period_ns, and `source[k]` the frame of that slot (a missing frame repeats the one before).
struct FrameTimeline
{
  std::int64_t first_ns = 0;
  std::int64_t period_ns = 0;
  std::vector<std::size_t> source;  // per slot: the index (into the sorted, de-duplicated stamps) shown
  std::size_t repeated = 0;         // slots that repeat the previous frame (gaps in the stream)
  std::size_t dropped = 0;          // frames with the same stamp as the one before (dropped)
  std::int64_t slotNs(std::size_t k) const { return first_ns + static_cast<std::int64_t>(k) * period_ns; }
  std::int64_t durationNs() const { return static_cast<std::int64_t>(source.size()) * period_ns; }
};

// `stamps_ns` sorted ascending. Throws SynthError("...") when there are fewer than two frames or a stamp falls
// between two slots of the grid (off it by more than a quarter of a period), naming the stamp.
FrameTimeline frameTimeline(const std::vector<std::int64_t>& stamps_ns);

// The stream index of the sample at sim time `ns`: round(ns * rate / 1e9), as drum_synth counts.
std::uint64_t sampleAt(std::int64_t ns, std::uint32_t rate);

// `n` samples of a stream from stream index `start`, where `samples[0]` is stream index `first`; silence where the
// stream has no samples (before it begins or after it ends).
std::vector<float> audioWindow(const std::vector<float>& samples, std::uint64_t first, std::uint64_t start,
                               std::size_t n);

// Each pixel of an rgb8 image as a factor x factor block.
std::vector<std::uint8_t> upscaleNearest(const std::uint8_t* rgb, int width, int height, int factor);

struct DrumLabel
{
  std::string code;
  std::array<std::uint8_t, 3> colour{};
};

// Height of the label strip under a frame upscaled by `factor` (even, at least 16 pixels).
int labelStripHeight(int factor);

// Whether each drum is lit at sim time `t_ns`: a hit (stamp, drum index) lights its drum from its stamp for
// `flash_ns`.
std::vector<bool> litDrums(const std::vector<std::pair<std::int64_t, std::size_t>>& hits, std::int64_t t_ns,
                           std::int64_t flash_ns, std::size_t drums);

// Draws the strip: one box per drum across the width of rows [top, top + strip height) of an rgb8 image, its code
// in the drum's colour on dark grey, or in black on the drum's colour while it is lit.
void drawLabelStrip(std::vector<std::uint8_t>& rgb, int width, int top, int strip_height,
                    const std::vector<DrumLabel>& labels, const std::vector<bool>& lit);

// An MP4 (H.264 yuv420p + AAC, faststart) from rgb8 frames fed one by one to `ffmpeg` on a pipe, with the audio of
// a WAV file muxed in. Written as OUT.partial and renamed by commit(); destroyed without commit (an error), ffmpeg
// is stopped and the partial file removed.
class Mp4Writer
{
public:
  struct Options
  {
    int width = 0, height = 0;  // even
    std::int64_t frame_period_ns = 0;
    std::string audio_wav;  // its channels become the AAC stream's
    int crf = 18;
    std::string ffmpeg = "ffmpeg";
    std::string log_path;  // ffmpeg's messages (default OUT.ffmpeg.log), removed when done
  };
  Mp4Writer(const std::string& out_path, const Options& options);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  void writeFrame(const std::vector<std::uint8_t>& rgb);
  void commit();
  std::size_t frames() const { return frames_; }

private:
  void stop();
  std::string ffmpegError() const;

  std::string path_, partial_, log_;
  Options options_;
  pid_t pid_ = -1;
  int pipe_ = -1;
  std::size_t frames_ = 0;
  bool committed_ = false;
};

}  // namespace drum_audio

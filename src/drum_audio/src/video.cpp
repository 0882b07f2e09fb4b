#include "drum_audio/video.h"

#include "drum_audio/voice.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace drum_audio
{

FrameTimeline frameTimeline(const std::vector<std::int64_t>& stamps_ns)
{
  FrameTimeline t;
  std::vector<std::int64_t> stamps;
  for (std::int64_t s : stamps_ns)
  {
    if (!stamps.empty() && s == stamps.back())
    {
      ++t.dropped;
      continue;
    }
    if (!stamps.empty() && s < stamps.back())
      throw SynthError("the frame stamps are not in order");
    stamps.push_back(s);
  }
  if (stamps.size() < 2)
    throw SynthError("fewer than two camera frames (" + std::to_string(stamps.size()) + ")");
  std::map<std::int64_t, std::size_t> spacing;
  for (std::size_t i = 1; i < stamps.size(); ++i)
    ++spacing[stamps[i] - stamps[i - 1]];
  t.period_ns = std::max_element(spacing.begin(), spacing.end(), [](const auto& a, const auto& b) {
                  return a.second < b.second;
                })->first;
  t.first_ns = stamps.front();
  for (std::size_t i = 0; i < stamps.size(); ++i)
  {
    const std::int64_t offset = stamps[i] - t.first_ns;
    const std::int64_t slot = (offset + t.period_ns / 2) / t.period_ns;
    if (std::llabs(offset - slot * t.period_ns) > t.period_ns / 4)
      throw SynthError("the frame at " + std::to_string(stamps[i] / 1e9) + " s is off the camera's grid of " +
                       std::to_string(t.period_ns / 1e6) + " ms from " + std::to_string(t.first_ns / 1e9) + " s");
    if (static_cast<std::size_t>(slot) < t.source.size())
      throw SynthError("two frames fall in the slot of " + std::to_string(t.slotNs(slot) / 1e9) + " s");
    while (t.source.size() < static_cast<std::size_t>(slot))
    {
      t.source.push_back(t.source.back());
      ++t.repeated;
    }
    t.source.push_back(i);
  }
  return t;
}

std::uint64_t sampleAt(std::int64_t ns, std::uint32_t rate)
{
  if (ns < 0)
    throw SynthError("a negative sim time");
  const unsigned __int128 v = static_cast<unsigned __int128>(ns) * rate + 500000000u;
  return static_cast<std::uint64_t>(v / 1000000000u);
}

std::vector<float> audioWindow(const std::vector<float>& samples, std::uint64_t first, std::uint64_t start,
                               std::size_t n)
{
  std::vector<float> out(n, 0.0f);
  const std::uint64_t end = first + samples.size();
  const std::uint64_t from = std::max(first, start), to = std::min<std::uint64_t>(end, start + n);
  for (std::uint64_t i = from; i < to; ++i)
    out[i - start] = samples[i - first];
  return out;
}

std::vector<std::uint8_t> upscaleNearest(const std::uint8_t* rgb, int width, int height, int factor)
{
  const cv::Mat in(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * factor * height * factor * 3);
  cv::Mat big(height * factor, width * factor, CV_8UC3, out.data());
  cv::resize(in, big, big.size(), 0, 0, cv::INTER_NEAREST);
  return out;
}

int labelStripHeight(int factor)
{
  const int h = std::max(16, 4 * factor);
  return h + (h % 2);
}

std::vector<bool> litDrums(const std::vector<std::pair<std::int64_t, std::size_t>>& hits, std::int64_t t_ns,
                           std::int64_t flash_ns, std::size_t drums)
{
  std::vector<bool> lit(drums, false);
  for (const auto& [stamp, drum] : hits)
    if (drum < drums && stamp <= t_ns && t_ns < stamp + flash_ns)
      lit[drum] = true;
  return lit;
}

void drawLabelStrip(std::vector<std::uint8_t>& rgb, int width, int top, int strip_height,
                    const std::vector<DrumLabel>& labels, const std::vector<bool>& lit)
{
  cv::Mat strip(strip_height, width, CV_8UC3, rgb.data() + static_cast<std::size_t>(top) * width * 3);
  strip.setTo(cv::Scalar(16, 16, 16));
  if (labels.empty())
    return;
  const int n = static_cast<int>(labels.size());
  const double scale = strip_height / 40.0;
  const int thickness = std::max(1, strip_height / 16);
  for (int i = 0; i < n; ++i)
  {
    const int x0 = i * width / n, x1 = (i + 1) * width / n;
    const cv::Rect box(x0 + 1, 1, std::max(1, x1 - x0 - 2), strip_height - 2);
    const auto& c = labels[i].colour;
    const cv::Scalar colour(c[0], c[1], c[2]);  // the buffer is RGB: channel order as stored
    const bool on = i < static_cast<int>(lit.size()) && lit[i];
    cv::rectangle(strip, box, on ? colour : cv::Scalar(48, 48, 48), cv::FILLED);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(labels[i].code, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    const cv::Point at(x0 + (x1 - x0 - size.width) / 2, (strip_height + size.height) / 2);
    cv::putText(strip, labels[i].code, at, cv::FONT_HERSHEY_SIMPLEX, scale, on ? cv::Scalar(0, 0, 0) : colour,
                thickness, cv::LINE_AA);
  }
}

namespace
{

std::string rate(std::int64_t period_ns)
{
  return "1000000000/" + std::to_string(period_ns);
}

}  // namespace

Mp4Writer::Mp4Writer(const std::string& out_path, const Options& options)
  : path_(out_path)
  , partial_(out_path + ".partial")
  , log_(options.log_path.empty() ? out_path + ".ffmpeg.log" : options.log_path)
  , options_(options)
{
  if (options.width <= 0 || options.height <= 0 || options.width % 2 || options.height % 2)
    throw SynthError(out_path + ": the frame size " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " is not a positive even size (H.264 in yuv420p needs one)");
  if (options.frame_period_ns <= 0)
    throw SynthError(out_path + ": the frame period must be positive");
  const std::vector<std::string> args = {
    options.ffmpeg, "-hide_banner", "-loglevel", "error", "-y",
    // the frames, raw rgb24 on stdin at the camera's own rate
    "-f", "rawvideo", "-pix_fmt", "rgb24", "-video_size",
    std::to_string(options.width) + "x" + std::to_string(options.height), "-framerate", rate(options.frame_period_ns),
    "-i", "pipe:0",
    // the audio, already cut to start at the first frame's stamp
    "-i", options.audio_wav, "-map", "0:v:0", "-map", "1:a:0",
    // H.264 (yuv420p, high profile) and AAC in an MP4 whose index comes first: what browsers play
    "-c:v", "libx264", "-preset", "medium", "-crf", std::to_string(options.crf), "-pix_fmt", "yuv420p", "-profile:v",
    "high", "-c:a", "aac", "-b:a", "192k", "-movflags", "+faststart", "-f", "mp4", partial_
  };
  int fds[2];
  if (pipe(fds) != 0)
    throw SynthError(out_path + ": cannot make a pipe to ffmpeg: " + std::strerror(errno));
  const int log_fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0)
  {
    ::close(fds[0]);
    ::close(fds[1]);
    throw SynthError(log_ + ": cannot write ffmpeg's log: " + std::strerror(errno));
  }
  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an EPIPE from write(), reported, not a silent exit
  pid_ = fork();
  if (pid_ == 0)
  {
    dup2(fds[0], 0);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv;
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  ::close(fds[0]);
  ::close(log_fd);
  if (pid_ < 0)
  {
    ::close(fds[1]);
    throw SynthError(out_path + ": cannot start ffmpeg: " + std::strerror(errno));
  }
  pipe_ = fds[1];
}

std::string Mp4Writer::ffmpegError() const
{
  std::ifstream in(log_);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
    text.pop_back();
  if (text.size() > 1500)
    text = "..." + text.substr(text.size() - 1500);
  return text.empty() ? "(no message)" : text;
}

void Mp4Writer::writeFrame(const std::vector<std::uint8_t>& rgb)
{
  const std::size_t size = static_cast<std::size_t>(options_.width) * options_.height * 3;
  if (rgb.size() != size)
    throw SynthError(path_ + ": a frame of " + std::to_string(rgb.size()) + " bytes, not " + std::to_string(size));
  std::size_t done = 0;
  while (done < size)
  {
    const ssize_t n = ::write(pipe_, rgb.data() + done, size - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
    {
      stop();
      throw SynthError(path_ + ": ffmpeg stopped taking frames: " + ffmpegError());
    }
    done += static_cast<std::size_t>(n);
  }
  ++frames_;
}

void Mp4Writer::stop()
{
  if (pipe_ >= 0)
  {
    ::close(pipe_);
    pipe_ = -1;
  }
  if (pid_ > 0)
  {
    if (!committed_)
      kill(pid_, SIGTERM);
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR)
    {
    }
    pid_ = -1;
  }
}

void Mp4Writer::commit()
{
  ::close(pipe_);
  pipe_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR)
  {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
  {
    const std::string why = WIFEXITED(status) && WEXITSTATUS(status) == 127
                                ? "ffmpeg is not installed (" + options_.ffmpeg + "): " + ffmpegError()
                                : "ffmpeg failed: " + ffmpegError();
    throw SynthError(path_ + ": " + why);
  }
  if (std::rename(partial_.c_str(), path_.c_str()) != 0)
    throw SynthError(path_ + ": cannot rename " + partial_ + " to it");
  committed_ = true;
  std::remove(log_.c_str());
}

Mp4Writer::~Mp4Writer()
{
  stop();
  if (!committed_)
  {
    std::remove(partial_.c_str());
    std::remove(log_.c_str());
  }
}

}  // namespace drum_audio

// bag_to_video BAG OUT.mp4: the head-camera frames of a recorded bag at their own rate, upscaled, with the recorded
// audio muxed in (H.264/AAC through Debian's ffmpeg) and the hits as labels under the picture.
#include "drum_audio/bag_audio.h"
#include "drum_audio/video.h"
#include "drum_audio/voice.h"
#include "drum_audio/wav_io.h"

#include <drum_description/kit.h>
#include <drum_msgs/DrumHits.h>
#include <drum_msgs/TrialDone.h>
#include <ros/package.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace
{

const char* kUsage = R"(usage: bag_to_video BAG OUT.mp4 [options]

Writes the head-camera frames of a recorded bag as an H.264/AAC MP4 (yuv420p, faststart: any browser plays it):
the frames at their own rate (the most common spacing of their stamps; a missing frame repeats the one before),
each pixel a block of --scale x --scale pixels (nearest neighbour), the recorded audio muxed in so that video time
0 is the first frame's stamp and audio sample 0 is the stream's sample round(stamp * rate), and under the picture
a strip with one label per drum of the kit, lit for 150 ms from each of its hits. OUT.mp4 is written as
OUT.mp4.partial and renamed when complete; on any error nothing is left under either name.

options:
  --scale N               integer upscaling factor (default 8: 64x64 frames become 512x512)
  --no-labels             no strip of hit labels (the frame is the camera's picture only)
  --kit FILE              the kit whose drums label the strip (default: drum_description's config/kit.yaml)
  --side-by-side DESIRED.wav
                          stereo audio: DESIRED.wav on the left channel, the recorded audio on the right (the
                          closed loop: what the network was asked to play against what the robot played)
  --desired-start S       sim time (s) of DESIRED.wav's first sample (default: the start of the bag's trial,
                          TrialDone.start, which is the desired audio's time 0 in the closed loop)
  --image-topic NAME      default /head_camera/image_raw
  --audio-topic NAME      default /drum/audio
  --crf N                 x264 quality, 0 (lossless) to 51 (default 18)
  --ffmpeg PATH           the ffmpeg to run (default: ffmpeg on PATH)
  -h, --help              this text
)";

constexpr std::int64_t kFlashNs = 150000000;

[[noreturn]] void usageError(const std::string& message)
{
  std::cerr << "bag_to_video: " << message << "\n(bag_to_video --help for usage)\n";
  std::exit(2);
}

int intOption(const std::string& name, const std::string& value, int lo, int hi)
{
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end || v < lo || v > hi)
    usageError(name + " needs an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not '" + value +
               "'");
  return static_cast<int>(v);
}

struct Camera
{
  int width = 0, height = 0;
  std::vector<std::int64_t> stamps_ns;
  std::vector<std::vector<std::uint8_t>> frames;  // rgb8, width * height * 3
};

Camera readCamera(rosbag::Bag& bag, const std::string& path, const std::string& topic)
{
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  if (view.size() == 0)
    throw drum_audio::SynthError(path + ": no camera frames: " + drum_audio::noMessagesOn(bag, path, topic));
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> frames;
  Camera cam;
  for (const rosbag::MessageInstance& m : view)
  {
    const auto img = m.instantiate<sensor_msgs::Image>();
    if (!img)
      throw drum_audio::SynthError(path + ": " + topic + " holds " + m.getDataType() +
                                   " messages, not sensor_msgs/Image");
    const bool rgb = img->encoding == "rgb8", bgr = img->encoding == "bgr8";
    if (!rgb && !bgr)
      throw drum_audio::SynthError(path + ": " + topic + " has " + img->encoding + " images (rgb8 or bgr8 expected)");
    if (cam.width == 0)
    {
      cam.width = static_cast<int>(img->width);
      cam.height = static_cast<int>(img->height);
      if (cam.width == 0 || cam.height == 0)
        throw drum_audio::SynthError(path + ": " + topic + " has empty images");
    }
    if (static_cast<int>(img->width) != cam.width || static_cast<int>(img->height) != cam.height)
      throw drum_audio::SynthError(path + ": the image size on " + topic + " changes from " +
                                   std::to_string(cam.width) + "x" + std::to_string(cam.height) + " to " +
                                   std::to_string(img->width) + "x" + std::to_string(img->height));
    if (img->step < img->width * 3 || img->data.size() < static_cast<std::size_t>(img->step) * img->height)
      throw drum_audio::SynthError(path + ": an image on " + topic + " has fewer bytes than its size needs");
    std::vector<std::uint8_t> px(static_cast<std::size_t>(cam.width) * cam.height * 3);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        for (int c = 0; c < 3; ++c)
          px[(static_cast<std::size_t>(y) * cam.width + x) * 3 + c] =
              img->data[static_cast<std::size_t>(y) * img->step + x * 3 + (bgr ? 2 - c : c)];
    frames.emplace_back(static_cast<std::int64_t>(img->header.stamp.toNSec()), std::move(px));
  }
  std::stable_sort(frames.begin(), frames.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [stamp, px] : frames)
  {
    cam.stamps_ns.push_back(stamp);
    cam.frames.push_back(std::move(px));
  }
  return cam;
}

std::string seconds(std::int64_t ns)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", ns / 1e9);
  return buf;
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> positional;
  std::string image_topic = "/head_camera/image_raw", audio_topic = "/drum/audio", kit_path, desired_path,
              ffmpeg = "ffmpeg";
  std::optional<double> desired_start;
  int scale = 8, crf = 18;
  bool labels = true;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
        usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--scale")
      scale = intOption(a, value(), 1, 64);
    else if (a == "--crf")
      crf = intOption(a, value(), 0, 51);
    else if (a == "--no-labels")
      labels = false;
    else if (a == "--kit")
      kit_path = value();
    else if (a == "--side-by-side")
      desired_path = value();
    else if (a == "--desired-start")
    {
      const std::string v = value();
      char* end = nullptr;
      desired_start = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !std::isfinite(*desired_start) || *desired_start < 0)
        usageError("--desired-start needs a time in seconds, not '" + v + "'");
    }
    else if (a == "--image-topic")
      image_topic = value();
    else if (a == "--audio-topic")
      audio_topic = value();
    else if (a == "--ffmpeg")
      ffmpeg = value();
    else if (a.size() > 1 && a[0] == '-')
      usageError("unknown option " + a);
    else
      positional.push_back(a);
  }
  if (positional.size() != 2)
    usageError("expected BAG and OUT.mp4");
  if (desired_start && desired_path.empty())
    usageError("--desired-start goes with --side-by-side");
  const std::string& bag_path = positional[0];
  const std::string& out_path = positional[1];

  std::filesystem::path tmp;
  int rc = 1;
  try
  {
    std::vector<drum_audio::DrumLabel> kit_labels;
    std::vector<std::string> codes;
    if (labels)
    {
      if (kit_path.empty())
      {
        const std::string dir = ros::package::getPath("drum_description");
        if (dir.empty())
          usageError("cannot find the ROS package drum_description (source the workspace, or give --kit)");
        kit_path = dir + "/config/kit.yaml";
      }
      for (const auto& d : drum_description::Kit::fromFile(kit_path).drums())
      {
        drum_audio::DrumLabel l{ d.code, {} };
        for (int c = 0; c < 3; ++c)
          l.colour[c] = static_cast<std::uint8_t>(std::lround(std::clamp(d.colour[c], 0.0, 1.0) * 255));
        kit_labels.push_back(l);
        codes.push_back(d.code);
      }
    }

    rosbag::Bag bag;
    drum_audio::openBag(bag, bag_path);
    const Camera cam = readCamera(bag, bag_path, image_topic);
    {
      rosbag::View audio_view(bag, rosbag::TopicQuery(audio_topic));
      if (audio_view.size() == 0)
        throw drum_audio::SynthError(bag_path + ": no audio: " + drum_audio::noMessagesOn(bag, bag_path, audio_topic));
    }
    const drum_audio::BagAudio audio =
        drum_audio::readBagAudio(bag, bag_path, audio_topic, [&](std::uint64_t n, std::uint64_t before) {
          std::fprintf(stderr, "bag_to_video: %s: gap of %llu audio samples before sample %llu, filled with silence\n",
                       bag_path.c_str(), static_cast<unsigned long long>(n), static_cast<unsigned long long>(before));
        });
    drum_audio::FrameTimeline timeline;
    try
    {
      timeline = drum_audio::frameTimeline(cam.stamps_ns);
    }
    catch (const drum_audio::SynthError& e)
    {
      throw drum_audio::SynthError(bag_path + ": " + image_topic + ": " + e.what());
    }
    if (timeline.repeated)
      std::fprintf(stderr, "bag_to_video: %s: %zu camera frames missing, each replaced by the frame before\n",
                   bag_path.c_str(), timeline.repeated);

    std::vector<std::pair<std::int64_t, std::size_t>> hits;
    std::optional<std::int64_t> trial_start;
    for (const rosbag::MessageInstance& m :
         rosbag::View(bag, rosbag::TopicQuery(std::vector<std::string>{ "/drum/hits", "/drum_sim/trial_done" })))
    {
      if (const auto h = m.instantiate<drum_msgs::DrumHits>())
      {
        for (const auto& hit : h->hits)
          for (std::size_t d = 0; d < codes.size(); ++d)
            if (codes[d] == hit.drum)
              hits.emplace_back(static_cast<std::int64_t>(hit.stamp.toNSec()), d);
      }
      else if (const auto t = m.instantiate<drum_msgs::TrialDone>())
      {
        if (t->ok && !trial_start)
          trial_start = static_cast<std::int64_t>(t->start.toNSec());
      }
    }

    // The audio under the video: from the first frame's stamp, as long as the frames.
    const std::uint32_t rate = audio.sample_rate;
    const std::uint64_t s0 = drum_audio::sampleAt(timeline.first_ns, rate);
    const std::uint64_t s1 = drum_audio::sampleAt(timeline.first_ns + timeline.durationNs(), rate);
    const std::size_t n = static_cast<std::size_t>(s1 - s0);
    const std::vector<float> played = drum_audio::audioWindow(audio.samples, audio.first_sample, s0, n);
    const bool stereo = !desired_path.empty();
    std::vector<float> pcm;
    std::string desired_note;
    if (stereo)
    {
      if (!desired_start && !trial_start)
        throw drum_audio::SynthError(bag_path +
                                     ": no successful /drum_sim/trial_done, so the desired audio's start "
                                     "is unknown (give --desired-start S)");
      const std::int64_t start_ns =
          desired_start ? static_cast<std::int64_t>(std::llround(*desired_start * 1e9)) : *trial_start;
      drum_audio::WavData desired = drum_audio::readWav(desired_path);
      if (desired.sample_rate != rate)
        desired.samples = drum_audio::resample(desired.samples, desired.sample_rate, rate);
      const std::vector<float> left =
          drum_audio::audioWindow(desired.samples, drum_audio::sampleAt(start_ns, rate), s0, n);
      pcm.resize(2 * n);
      for (std::size_t i = 0; i < n; ++i)
      {
        pcm[2 * i] = left[i];
        pcm[2 * i + 1] = played[i];
      }
      desired_note = "; left channel " + desired_path + " from " + seconds(start_ns) + " s, right the recording";
    }

    char tmpl[] = "/tmp/bag_to_video.XXXXXX";
    if (const char* t = std::getenv("TMPDIR"); t && *t)
    {
      const std::string s = std::string(t) + "/bag_to_video.XXXXXX";
      std::vector<char> buf(s.begin(), s.end());
      buf.push_back('\0');
      if (!mkdtemp(buf.data()))
        throw drum_audio::SynthError(s + ": cannot make a temporary folder");
      tmp = buf.data();
    }
    else
    {
      if (!mkdtemp(tmpl))
        throw drum_audio::SynthError(std::string(tmpl) + ": cannot make a temporary folder");
      tmp = tmpl;
    }
    const std::string wav_path = (tmp / "audio.wav").string();
    {
      drum_audio::WavWriter wav(wav_path, rate, drum_audio::WavWriter::Format::Float32, stereo ? 2 : 1);
      if (stereo)
        wav.write(pcm.data(), n);
      else
        wav.write(played.data(), n);
      wav.commit();
    }

    const int w = cam.width * scale, h_img = cam.height * scale;
    const int strip = labels ? drum_audio::labelStripHeight(scale) : 0;
    const int width = w + (w % 2), height = h_img + strip + ((h_img + strip) % 2);
    drum_audio::Mp4Writer::Options options;
    options.width = width;
    options.height = height;
    options.frame_period_ns = timeline.period_ns;
    options.audio_wav = wav_path;
    options.crf = crf;
    options.ffmpeg = ffmpeg;
    options.log_path = (tmp / "ffmpeg.log").string();
    drum_audio::Mp4Writer mp4(out_path, options);
    std::vector<std::uint8_t> frame(static_cast<std::size_t>(width) * height * 3, 0);
    for (std::size_t k = 0; k < timeline.source.size(); ++k)
    {
      const auto big = drum_audio::upscaleNearest(cam.frames[timeline.source[k]].data(), cam.width, cam.height, scale);
      for (int y = 0; y < h_img; ++y)
        std::copy_n(big.data() + static_cast<std::size_t>(y) * w * 3, w * 3,
                    frame.data() + static_cast<std::size_t>(y) * width * 3);
      if (labels)
        drum_audio::drawLabelStrip(frame, width, h_img, strip, kit_labels,
                                   drum_audio::litDrums(hits, timeline.slotNs(k), kFlashNs, kit_labels.size()));
      mp4.writeFrame(frame);
    }
    mp4.commit();
    const double fps = 1e9 / timeline.period_ns;
    std::fprintf(stderr,
                 "bag_to_video: %s: %zu frames at %.6g Hz (%s s) from %s s, %dx%d (x%d%s); %s audio at %u Hz, "
                 "samples %llu..%llu, sample 0 at the first frame's stamp (sync offset %+.4f ms); the recording's "
                 "audio runs %llu..%llu%s\n",
                 out_path.c_str(), timeline.source.size(), fps, seconds(timeline.durationNs()).c_str(),
                 seconds(timeline.first_ns).c_str(), width, height, scale, labels ? ", hit labels" : "",
                 stereo ? "stereo" : "mono", rate, static_cast<unsigned long long>(s0),
                 static_cast<unsigned long long>(s1), (s0 * 1e9 / rate - timeline.first_ns) / 1e6,
                 static_cast<unsigned long long>(audio.first_sample), static_cast<unsigned long long>(audio.end()),
                 desired_note.c_str());
    rc = 0;
  }
  catch (const rosbag::BagException& e)
  {
    std::cerr << "bag_to_video: " << bag_path
              << ": cannot read the bag (truncated, corrupt or not a bag?): " << e.what() << "\n";
  }
  catch (const std::exception& e)
  {
    std::cerr << "bag_to_video: " << e.what() << "\n";
  }
  if (!tmp.empty())
  {
    std::error_code ignored;
    std::filesystem::remove_all(tmp, ignored);
  }
  return rc;
}

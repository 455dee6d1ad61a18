#pragma once
// MP4 output through OpenCV's FFmpeg backend: the annotated stereo video of a run.
//
//   Mp4Writer video("out/stereo.mp4", 10.0, cv::Size(1280, 480));
//   video.Write(SideBySide(left, right));   // every perception frame
//   video.Close();                          // on stop; the destructor too
//
// The file is only playable once finalised (the moov atom is written at the end), so Close()
// runs on every exit path, including a SIGINT stop. Frames of another size are letterboxed
// into the video's size rather than rejected, so one odd frame never ends a recording.
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace pointguard::app {

// The codec of a run's video. H.264 plays everywhere (browsers, GitHub) but OpenCV drives
// libx264 runs at its default preset (OpenCV 4.6 passes no encoder options): about 10 ms of
// CPU per 1280x480 frame, more than the rest of a lockstep dataset run (bench_pipeline).
// MPEG-4 part 2 costs about 2 ms a frame and plays in desktop players (VLC, mpv, ffplay,
// QuickTime) but not in browsers: `run` writes it by default, the demo writes H.264.
enum class VideoCodec { kH264, kMpeg4 };
const char* VideoCodecName(VideoCodec codec);                   // "h264" | "mpeg4"
bool ParseVideoCodec(const std::string& text, VideoCodec& codec);  // false for anything else

class Mp4Writer {
 public:
  // Opens `path` with `codec` ('avc1' or 'mp4v'); H.264 falls back to 'mp4v' when FFmpeg has
  // no H.264 encoder. Throws std::runtime_error naming the path when nothing opens or the size
  // or rate is invalid.
  Mp4Writer(const std::string& path, double fps, cv::Size frame_size, VideoCodec codec = VideoCodec::kH264);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // Appends a BGR (or grey) frame; never throws.
  void Write(const cv::Mat& frame);
  void Close();  // finalises the file; idempotent

  const std::string& path() const { return path_; }
  const std::string& codec() const { return codec_; }  // "avc1" or "mp4v"
  std::int64_t frames() const { return frames_; }
  cv::Size frame_size() const { return size_; }

 private:
  std::string path_;
  std::string codec_;
  cv::Size size_;
  cv::VideoWriter writer_;
  cv::Mat scratch_;  // reused for conversions, so steady-state writes do not allocate
  std::int64_t frames_ = 0;
};

}  // namespace pointguard::app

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

class Mp4Writer {
 public:
  // Opens `path` with the 'avc1' (H.264) codec when FFmpeg has an encoder for it, else
  // 'mp4v' (MPEG-4 part 2). Throws std::runtime_error naming the path when neither opens or
  // the size or rate is invalid.
  Mp4Writer(const std::string& path, double fps, cv::Size frame_size);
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

#include "pointguard/app/record/video_writer.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace pointguard::app {

const char* VideoCodecName(VideoCodec codec) { return codec == VideoCodec::kMpeg4 ? "mpeg4" : "h264"; }

bool ParseVideoCodec(const std::string& text, VideoCodec& codec) {
  if (text == "h264") {
    codec = VideoCodec::kH264;
  } else if (text == "mpeg4") {
    codec = VideoCodec::kMpeg4;
  } else {
    return false;
  }
  return true;
}

Mp4Writer::Mp4Writer(const std::string& path, double fps, cv::Size frame_size, VideoCodec codec)
    : path_(path), size_(frame_size) {
  if (!(fps > 0.0) || frame_size.width <= 0 || frame_size.height <= 0) {
    throw std::runtime_error(path + ": video fps " + std::to_string(fps) + " and size " +
                             std::to_string(frame_size.width) + "x" +
                             std::to_string(frame_size.height) + " must be positive");
  }
  // H.264 plays everywhere (browsers, GitHub); MPEG-4 part 2 is the encoder FFmpeg always has.
  const std::vector<const char*> fourccs =
      codec == VideoCodec::kH264 ? std::vector<const char*>{"avc1", "mp4v"} : std::vector<const char*>{"mp4v"};
  for (const char* fourcc : fourccs) {
    try {
      writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]),
                   fps, frame_size, true);
    } catch (const cv::Exception&) {
      writer_.release();
    }
    if (writer_.isOpened()) {
      codec_ = fourcc;
      return;
    }
  }
  throw std::runtime_error(path + ": cannot open an MP4 writer (OpenCV FFmpeg backend, " +
                           (codec == VideoCodec::kH264 ? "avc1 or mp4v)" : "mp4v)"));
}

Mp4Writer::~Mp4Writer() { Close(); }

void Mp4Writer::Write(const cv::Mat& frame) {
  if (!writer_.isOpened() || frame.empty()) return;
  const cv::Mat* bgr = &frame;
  if (frame.type() == CV_8UC1) {
    cv::cvtColor(frame, scratch_, cv::COLOR_GRAY2BGR);
    bgr = &scratch_;
  } else if (frame.type() != CV_8UC3) {
    return;  // not an 8-bit image: nothing sensible to encode
  }
  if (bgr->size() != size_) {
    // Letterbox: scale to fit, centre on black.
    const double scale = std::min(static_cast<double>(size_.width) / bgr->cols,
                                  static_cast<double>(size_.height) / bgr->rows);
    const cv::Size fitted(std::max(1, cvRound(bgr->cols * scale)), std::max(1, cvRound(bgr->rows * scale)));
    cv::Mat resized;
    cv::resize(*bgr, resized, fitted, 0, 0, cv::INTER_AREA);
    scratch_.create(size_, CV_8UC3);
    scratch_.setTo(cv::Scalar::all(0));
    resized.copyTo(scratch_(cv::Rect((size_.width - fitted.width) / 2,
                                     (size_.height - fitted.height) / 2, fitted.width, fitted.height)));
    bgr = &scratch_;
  }
  try {
    writer_.write(*bgr);
    ++frames_;
  } catch (const cv::Exception&) {
    // An encoder failure must not end the run; the frame count tells what reached the file.
  }
}

void Mp4Writer::Close() {
  if (writer_.isOpened()) writer_.release();
}

}  // namespace pointguard::app

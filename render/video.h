#pragma once
/// @file
/// MP4 (H.264) video output through an ffmpeg child process fed raw RGB
/// frames over a local socket. Odd frame sizes are padded to even ones
/// (libx264 needs them), pixels are yuv420p, and the bitexact flags keep the
/// file free of version strings and dates (docs/dependencies.md). The video is written
/// to a temporary file next to the target and renamed on a successful
/// Close(): a failed or abandoned recording leaves no file behind.

#include <string>
#include <sys/types.h>

#include "render/image.h"

namespace mrsim::render {

struct VideoOptions {
  double fps = 30;                  ///< Frames per second, in (0, 1000].
  int crf = 20;                     ///< x264 constant rate factor, 0 (lossless) .. 51.
  std::string preset = "veryfast";  ///< x264 preset.
  /// The ffmpeg program: a path, or a name looked up on PATH. Empty: the
  /// environment variable MRSIM_FFMPEG if set, else "ffmpeg".
  std::string ffmpeg;
};

/// Path of the ffmpeg program that VideoWriter would run for `program`
/// (same rules as VideoOptions::ffmpeg), or "" if there is none.
std::string FindFfmpeg(const std::string& program = "");

/// Records frames of one size into an MP4 file.
class VideoWriter {
 public:
  /// Starts ffmpeg writing `path` from width x height frames. Throws
  /// RenderError when ffmpeg is missing, the options are out of range, the
  /// size is outside 1..16384, or the temporary file cannot be made.
  VideoWriter(const std::string& path, int width, int height, const VideoOptions& options = {});
  /// Abandons an unclosed recording: stops ffmpeg, removes the temporary file.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame; it must have the size given at construction. Throws
  /// RenderError (with ffmpeg's message) if ffmpeg has failed; the recording
  /// is then abandoned.
  void AddFrame(const Image& frame);

  /// Finishes the file and renames it to the target path. Throws RenderError
  /// with ffmpeg's message if encoding failed (nothing is left at the path).
  void Close();

  int frame_count() const { return frames_; }
  /// Size of the encoded video: the frame size rounded up to even numbers.
  int encoded_width() const { return width_ + (width_ & 1); }
  int encoded_height() const { return height_ + (height_ & 1); }
  const std::string& path() const { return path_; }

 private:
  void Abandon();
  std::string LogTail() const;

  std::string path_, temp_path_, log_path_;
  int width_ = 0, height_ = 0;
  int frames_ = 0;
  int socket_ = -1;
  pid_t pid_ = -1;
};

}  // namespace mrsim::render

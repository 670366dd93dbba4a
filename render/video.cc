#include "render/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "render/error.h"

extern char** environ;

namespace mrsim::render {

namespace {

namespace fs = std::filesystem;

bool IsExecutable(const std::string& p) { return ::access(p.c_str(), X_OK) == 0 && !fs::is_directory(p); }

}  // namespace

std::string FindFfmpeg(const std::string& program) {
  std::string name = program;
  if (name.empty()) {
    const char* env = std::getenv("MRSIM_FFMPEG");
    name = env && *env ? env : "ffmpeg";
  }
  if (name.find('/') != std::string::npos) return IsExecutable(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + name;
    if (IsExecutable(candidate)) return candidate;
  }
  return "";
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, const VideoOptions& options)
    : path_(path), width_(width), height_(height) {
  const std::string where = "VideoWriter(\"" + path + "\")";
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw RenderError(where + ": frame size " + std::to_string(width) + "x" + std::to_string(height) +
                      " is outside 1..16384");
  if (!(std::isfinite(options.fps) && options.fps > 0 && options.fps <= 1000))
    throw RenderError(where + ": fps must be in (0, 1000], got " + std::to_string(options.fps));
  if (options.crf < 0 || options.crf > 51) throw RenderError(where + ": crf must be in 0..51");
  if (options.preset.empty() || options.preset.find_first_not_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos)
    throw RenderError(where + ": bad x264 preset \"" + options.preset + "\"");
  const std::string ffmpeg = FindFfmpeg(options.ffmpeg);
  if (ffmpeg.empty()) {
    const std::string wanted = options.ffmpeg.empty() ? (std::getenv("MRSIM_FFMPEG") ? std::getenv("MRSIM_FFMPEG") : "ffmpeg")
                                                      : options.ffmpeg;
    throw RenderError(where + ": ffmpeg not found (looked for \"" + wanted +
                      "\"); install the Debian package ffmpeg (make deps) or set MRSIM_FFMPEG");
  }

  const fs::path target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  auto make_temp = [&](const std::string& suffix) {
    std::string leaf(".");
    leaf.append(target.filename().string()).append(suffix).append(".XXXXXX");
    const std::string t = (dir / leaf).string();
    std::vector<char> buf(t.begin(), t.end());
    buf.push_back('\0');
    const int fd = ::mkostemp(buf.data(), O_CLOEXEC);
    if (fd < 0) throw RenderError(where + ": cannot create a temporary file in " + dir.string() + ": " + std::strerror(errno));
    return std::pair<int, std::string>(fd, buf.data());
  };
  auto [video_fd, video_tmp] = make_temp("");
  ::fchmod(video_fd, 0644);
  ::close(video_fd);
  temp_path_ = video_tmp;
  int log_fd = -1;
  try {
    auto [fd, log_tmp] = make_temp(".log");
    log_fd = fd;
    log_path_ = log_tmp;
  } catch (...) {
    std::remove(temp_path_.c_str());
    throw;
  }

  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
    ::close(log_fd);
    std::remove(temp_path_.c_str());
    std::remove(log_path_.c_str());
    throw RenderError(where + ": socketpair failed: " + std::strerror(errno));
  }
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.9g", options.fps);
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostats", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-video_size", size,
                                   "-framerate", fps, "-i", "pipe:0",
                                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v", "libx264", "-preset", options.preset,
                                   "-crf", std::to_string(options.crf), "-pix_fmt", "yuv420p",
                                   "-fflags", "+bitexact", "-flags:v", "+bitexact", "-map_metadata", "-1",
                                   "-f", "mp4", temp_path_};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_fd, 2);
  const int rc = ::posix_spawn(&pid_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(sv[1]);
  ::close(log_fd);
  if (rc != 0) {
    ::close(sv[0]);
    pid_ = -1;
    std::remove(temp_path_.c_str());
    std::remove(log_path_.c_str());
    throw RenderError(where + ": cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  socket_ = sv[0];
}

VideoWriter::~VideoWriter() { Abandon(); }

void VideoWriter::Abandon() {
  if (socket_ >= 0) ::close(socket_);
  socket_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  if (!temp_path_.empty()) std::remove(temp_path_.c_str());
  if (!log_path_.empty()) std::remove(log_path_.c_str());
  temp_path_.clear();
  log_path_.clear();
}

std::string VideoWriter::LogTail() const {
  std::ifstream in(log_path_);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (text.size() > 2000) {
    text.erase(0, text.size() - 2000);
    text.insert(0, "...");
  }
  return text.empty() ? "(no message)" : text;
}

void VideoWriter::AddFrame(const Image& frame) {
  if (socket_ < 0) throw RenderError("VideoWriter::AddFrame(\"" + path_ + "\"): the recording is closed");
  if (frame.width != width_ || frame.height != height_ || frame.rgb.size() != static_cast<size_t>(width_) * height_ * 3)
    throw RenderError("VideoWriter::AddFrame(\"" + path_ + "\"): frame is " + std::to_string(frame.width) + "x" +
                      std::to_string(frame.height) + ", expected " + std::to_string(width_) + "x" +
                      std::to_string(height_));
  const std::uint8_t* p = frame.rgb.data();
  size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::send(socket_, p, left, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(socket_);
      socket_ = -1;
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
      const std::string msg = LogTail();
      Abandon();
      throw RenderError("VideoWriter::AddFrame(\"" + path_ + "\"): ffmpeg stopped reading frames: " + msg);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  ++frames_;
}

void VideoWriter::Close() {
  if (pid_ < 0) throw RenderError("VideoWriter::Close(\"" + path_ + "\"): the recording is already closed");
  ::close(socket_);
  socket_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    const std::string msg = LogTail();
    const std::string how = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                              : "was killed by signal " + std::to_string(WTERMSIG(status));
    Abandon();
    throw RenderError("VideoWriter::Close(\"" + path_ + "\"): ffmpeg " + how + ": " + msg);
  }
  if (frames_ == 0) {
    Abandon();
    throw RenderError("VideoWriter::Close(\"" + path_ + "\"): no frames were added");
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    Abandon();
    throw RenderError("VideoWriter::Close(\"" + path_ + "\"): cannot rename the temporary file: " + err);
  }
  temp_path_.clear();
  std::remove(log_path_.c_str());
  log_path_.clear();
}

}  // namespace mrsim::render

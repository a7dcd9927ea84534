#pragma once
// Saving a run's raw camera frames so that `visnav drive` can replay them.
//
// Layout of a frame folder:
//   frames.csv                 index,stamp,file,right (one row per frame, in write order)
//   frame_000000.png ...       the (left) images, lossless PNG
//   right/frame_000000.png ... stereo frames only: the right images, in a subfolder so that an
//                              ImageFolderCamera on the folder sees only the left images (it
//                              does not descend into subfolders), and so that right/ is itself
//                              an image folder of the right camera.
// ImageFolderCamera replays such a folder from frames.csv (same indices, stamps and right
// images); stamps are written in the shortest text that reads back to the same double.
#include <memory>
#include <string>

#include "visnav/camera/frame.hpp"

namespace visnav::io {

/// Name of the index file in a frame folder, and of the stereo right-image subfolder.
inline constexpr const char* kFramesCsv = "frames.csv";
inline constexpr const char* kRightFramesFolder = "right";

struct FrameWriterOptions {
  /// PNG zlib level 0-9 (all lossless): 1 is several times faster than 9 for ~20% more bytes,
  /// the right trade inside a running loop.
  int png_compression = 1;
};

class CsvWriter;

class FrameWriter {
 public:
  using Options = FrameWriterOptions;
  /// Creates `folder` (and parents) if needed and starts frames.csv (an existing one is
  /// replaced; stale images are then not listed, so not replayed). visnav::Error naming the
  /// folder if it cannot be created or written, or for a compression outside 0-9.
  explicit FrameWriter(const std::string& folder, Options options = {});
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// Writes the frame's image (and right image, if any) and then its frames.csv row, flushed,
  /// so a crashed run still has a replayable folder. Files are numbered by write order
  /// (frame_000000.png, ...; natural order past 999999); the row keeps frame.index and
  /// frame.stamp. visnav::Error naming the file for an empty image or one that is not 8-bit
  /// BGR or grey (the types a Frame holds; grey frames replay as grey with the source's `grey`
  /// option).
  void write(const camera::Frame& frame);
  /// Flushes and closes frames.csv; visnav::Error if writing failed. Idempotent.
  void close();

  const std::string& folder() const { return folder_; }
  std::size_t frames_written() const { return written_; }

 private:
  std::string folder_;
  Options options_;
  std::unique_ptr<CsvWriter> csv_;
  std::size_t written_ = 0;
};

}  // namespace visnav::io

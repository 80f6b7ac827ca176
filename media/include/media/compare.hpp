#pragma once
/// Comparison views: a rendered frame beside a lab image, a rendered frame blended over a lab
/// image under a given alignment, a labelled grid montage, and a montage video of several runs.
#include <expected>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "media/image.hpp"
#include "media/overlay.hpp"
#include "media/video_writer.hpp"

namespace dem::media {

/// Maps simulation-image pixels to lab-image pixels: lab = scale * R(rotation) * sim + offset
/// (a similarity transform; y downwards in both).
struct Alignment {
  double scale = 1.0;        ///< lab px per sim px
  double rotation = 0.0;     ///< (unit: rad), counter-clockwise as seen on screen
  Point offset{0.0, 0.0};    ///< (unit: lab px)

  /// Scale and offset only (no rotation).
  static Alignment scaleOffset(double scale, Point offset);
  /// The similarity transform taking sim points a and b onto lab points a and b (two marked
  /// reference points, e.g. the box's two top corners). Fails when the sim points coincide.
  static std::expected<Alignment, std::string> fromPointPairs(Point simA, Point simB, Point labA,
                                                              Point labB);
  /// Applies the transform to a sim point.
  Point apply(Point sim) const;
};

/// `a` and `b` side by side (b scaled to a's height), each with its label in a corner box.
Image sideBySide(const Image& a, const Image& b, const std::string& labelA = "simulation",
                 const std::string& labelB = "lab");

/// `sim` drawn over `lab` with opacity `alpha` (0..1) after the alignment; the result has the
/// lab image's size.
Image blend(const Image& sim, const Image& lab, double alpha, const Alignment& alignment = {});

/// Images in a grid of `cols` columns, each scaled into a tile of the first image's size (or
/// `tileWidth` x `tileHeight` when given), with labels (may be shorter than images).
/// Fails when there are no images or cols < 1.
std::expected<Image, std::string> montage(std::span<const Image> images, int cols,
                                          std::span<const std::string> labels = {},
                                          int tileWidth = 0, int tileHeight = 0);

/// A grid video of several runs: each write() takes one frame per run and encodes the montage.
class MontageVideo {
 public:
  /// Opens `path` for a `cols`-column grid of `tiles` tiles of `tileWidth` x `tileHeight` px at
  /// `fps`, labelled with `labels` (one per tile).
  std::expected<void, std::string> open(const std::filesystem::path& path, int tiles, int cols,
                                        int tileWidth, int tileHeight, int fps,
                                        std::vector<std::string> labels = {});
  /// Encodes one grid frame; `frames.size()` must equal the tile count (frames are scaled to
  /// the tile size).
  std::expected<void, std::string> write(std::span<const Image> frames);
  /// Finishes the file.
  std::expected<void, std::string> close();

 private:
  VideoWriter mWriter;
  int mTiles = 0, mCols = 1, mTileWidth = 0, mTileHeight = 0;
  std::vector<std::string> mLabels;
};

/// `img` resampled (bilinear, through cairo) to `width` x `height` px.
Image resize(const Image& img, int width, int height);

}  // namespace dem::media

// coplanar calibrate VIDEO_OR_IMAGE_DIR --board COLSxROWS --square METRES
// --out DIR: camera.yml from a chessboard.
#include <cstdio>

#include "command.h"
#include "coplanar/calib/calibrate.h"
#include "coplanar/core/error.h"

namespace coplanar::cli {
namespace {

int RunCalibrate(int argc, char** argv) {
  std::string input, board, out;
  CalibrateOptions o;
  ArgParser p("calibrate",
              "Camera intrinsics from a chessboard filmed (a video) or "
              "photographed (a folder of images) in several poses: corners "
              "found with sub-pixel refinement, the most different views "
              "chosen (image coverage, size, tilt), OpenCV calibrateCamera, "
              "outlier views dropped. Writes DIR/camera.yml for `coplanar run "
              "--camera`, DIR/calibration.txt and DIR/coverage.png. Move the "
              "board over the whole image and tilt it by 20-45 deg.");
  p.AddPositional("INPUT", &input, "video file or folder of images");
  p.AddOption("board", "COLSxROWS", &board,
              "inner corners COLSxROWS (a board of 10x7 squares is 9x6)");
  p.AddOption("square", "METRES", &o.square_m, "side of one square, metres");
  p.AddOption("out", "DIR", &out, "output folder (created if absent)");
  p.AddOption("max-views", "N", &o.max_views, "views calibrated from at most");
  p.AddOption("min-views", "N", &o.min_views, "fewer usable views is an error");
  p.AddOption("max-frames", "N", &o.max_frames,
              "video: frames examined at most (spread over the clip)");
  p.AddFlag("k3", &o.estimate_k3, "also estimate k3 (wide-angle lenses)");
  if (!p.Parse(argc, argv)) return kExitOk;
  if (board.empty()) throw InputError("--board COLSxROWS is required");
  if (!p.Given("square")) throw InputError("--square METRES is required");
  if (out.empty()) throw InputError("--out: an output folder is required");
  ParseBoardSize(board, &o.board_cols, &o.board_rows);
  const CalibrateResult result = Calibrate(input, o);
  WriteCalibration(result, out);
  std::printf("%s%s/camera.yml\n", result.BriefReport().c_str(), out.c_str());
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("calibrate",
                 "camera.yml from a chessboard video or image folder",
                 RunCalibrate);

}  // namespace coplanar::cli

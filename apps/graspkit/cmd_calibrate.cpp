// graspkit calibrate intrinsics | hand-eye: the camera and where it sits, from chessboard images.
// This file: the shared options and helpers (calibrate_common.h) and `calibrate intrinsics`.
#include <algorithm>
#include <cctype>
#include <cstdio>

#include "calibrate_common.h"
#include "commands.h"
#include "graspkit/calibration/intrinsics_calibration.h"
#include "graspkit/config/json_config.h"
#include "graspkit/data/cornell.h"

namespace graspkit::cli {
namespace fs = std::filesystem;
using namespace graspkit::calibration;

namespace {

// "9x6" → (9, 6); false unless two decimal integers in [2, 1000] around one 'x'.
bool ParseBoardSize(const std::string& text, int& cols, int& rows) {
  const size_t x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == text.size()) return false;
  const auto number = [](const std::string& s, int& out) {
    if (s.size() > 4 || !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); }))
      return false;
    out = std::stoi(s);
    return out >= 2 && out <= 1000;
  };
  return number(text.substr(0, x), cols) && number(text.substr(x + 1), rows);
}

CLI::Validator BoardSizeCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        int cols = 0, rows = 0;
        if (ParseBoardSize(text, cols, rows)) return {};
        return "must be COLSxROWS inner corners, both integers >= 2 (e.g. 9x6), got \"" + text + "\"";
      },
      "COLSxROWS", "BOARD");
}

IntrinsicsParams ParamsFor(const std::string& distortion) {
  IntrinsicsParams p;
  p.distortion = distortion == "0"   ? DistortionModel::kNone
                 : distortion == "4" ? DistortionModel::kFour
                 : distortion == "8" ? DistortionModel::kRational
                                     : DistortionModel::kFive;
  return p;
}

void PrintIntrinsics(const IntrinsicsCalibration& c, const ChessboardSpec& board, size_t total,
                     const std::string& out) {
  const CameraIntrinsics& K = c.K;
  std::printf("intrinsics from %zu of %zu images (board %dx%d inner corners, %.1f mm squares)\n",
              c.views.size(), total, board.cols, board.rows, 1000 * board.square_m);
  PrintRejected(c.rejected);
  std::printf("RMS reprojection     %.4f px\n", c.rms_px);
  std::printf("fx fy                %.3f %.3f px\n", K.fx, K.fy);
  std::printf("cx cy                %.3f %.3f px\n", K.cx, K.cy);
  std::printf("image size           %dx%d\n", K.width, K.height);
  std::printf("distortion           ");
  static const char* kNames[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (size_t i = 0; i < K.distortion.size(); ++i)
    std::printf("%s%s %.6g", i ? "  " : "", kNames[i], K.distortion[i]);
  std::printf("%s\n", K.distortion.empty() ? "none" : "");
  if (!c.not_invertible.empty()) {
    std::printf("distortion note      %s: a grasp there cannot be deprojected (views that reach the image "
                "corners, or --distortion 4, give a model that holds there)\n",
                c.not_invertible.c_str());
  }
  std::printf("per-view RMS (px)\n");
  for (const ViewReprojection& v : c.views) std::printf("  %-30s %.4f\n", v.name.c_str(), v.rms_px);
  std::printf("wrote %s\n", out.c_str());
}

void RegisterIntrinsics(CLI::App& calibrate) {
  auto* cmd =
      calibrate.add_subcommand("intrinsics", "Camera intrinsics and lens distortion from chessboard images");
  struct Opts {
    BoardOpts board;
    std::string images, out, distortion = "5";
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--images", o->images,
                  "Folder of chessboard images (.png .jpg .jpeg .bmp .tif .tiff, name order)")
      ->required();
  AddBoardOptions(cmd, o->board);
  cmd->add_option("-o,--out", o->out, "Write the intrinsics here (camera.json)")->required();
  cmd->add_option("--distortion", o->distortion,
                  "Distortion coefficients: 5 (k1 k2 p1 p2 k3), 4 (k3 = 0), 8 (rational model) or 0 (none)")
      ->check(CLI::IsMember({"0", "4", "5", "8"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    CheckOutputFile(o->out);
    const ChessboardSpec board = BoardFrom(o->board);
    CheckImageFolder(o->images);
    std::vector<std::string> names;
    for (const fs::path& p : ListImages(o->images)) names.push_back(p.filename().string());
    const BoardObservations seen = FindChessboardsInFiles(o->images, names, board);
    RequireViews("intrinsics calibration", seen.found.size(), names.size(), seen.rejected);
    IntrinsicsCalibration c =
        CalibrateIntrinsics(seen.found, seen.image_size, board, ParamsFor(o->distortion));
    c.rejected = seen.rejected;
    WriteTextFileAtomic(o->out, IntrinsicsToJson(c.K).dump(2) + "\n");
    if (board.symmetric())
      std::fprintf(stderr, "graspkit: warning: %s\n", SymmetricBoardWarning(board, false).c_str());

    if (o->json) {
      nlohmann::json views = nlohmann::json::array();
      for (const ViewReprojection& v : c.views) views.push_back({{"image", v.name}, {"rms_px", v.rms_px}});
      PrintJson({{"camera", IntrinsicsToJson(c.K)},
                 {"distortion", c.K.distortion},
                 {"rms_px", c.rms_px},
                 {"board", ChessboardToJson(board)},
                 {"images", names.size()},
                 {"views", views},
                 {"rejected", RejectedJson(c.rejected)},
                 {"distortion_inverts_everywhere", c.not_invertible.empty()},
                 {"distortion_note", c.not_invertible},
                 {"output", o->out}});
    } else {
      PrintIntrinsics(c, board, names.size(), o->out);
    }
  });
}

}  // namespace

void AddBoardOptions(CLI::App* cmd, BoardOpts& o) {
  auto* board =
      cmd->add_option("--board", o.board, "Chessboard inner corners COLSxROWS, e.g. 9x6 (needs --square-m)")
          ->check(BoardSizeCheck());
  auto* square =
      cmd->add_option("--square-m", o.square_m, "Side of one chessboard square, metres")->check(Positive());
  auto* file =
      cmd->add_option("--board-file", o.board_file,
                      "board.json {\"cols\", \"rows\", \"square_m\"} in place of --board and --square-m");
  board->needs(square);
  square->needs(board);
  file->excludes(board)->excludes(square);
}

ChessboardSpec BoardFrom(const BoardOpts& o) {
  if (!o.board_file.empty()) {
    const nlohmann::json j = ReadJsonFile(o.board_file);
    try {
      return ChessboardFromJson(j);
    } catch (const DataError& e) {
      throw DataError(o.board_file + ": " + e.what());
    }
  }
  if (o.board.empty())
    throw UsageError("the board is required: --board COLSxROWS with --square-m, or --board-file");
  ChessboardSpec board;
  ParseBoardSize(o.board, board.cols, board.rows);
  board.square_m = o.square_m;
  return board;
}

void CheckImageFolder(const fs::path& dir) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_directory(dir, ec), "--images: ", dir.string(),
                      fs::exists(dir, ec) ? " is not a folder" : " does not exist");
}

std::vector<fs::path> ListImages(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool image =
        ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
    if (image && e.is_regular_file()) out.push_back(e.path());
  }
  GRASPKIT_CHECK_DATA(!out.empty(), "--images: no .png, .jpg, .jpeg, .bmp, .tif or .tiff images in ",
                      dir.string());
  std::sort(out.begin(), out.end());
  return out;
}

BoardObservations FindChessboardsInFiles(const fs::path& dir, const std::vector<std::string>& names,
                                         const ChessboardSpec& board, cv::Size expected_size) {
  BoardObservations seen;
  seen.image_size = expected_size;
  for (const std::string& name : names) {
    const fs::path path = dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      seen.rejected.push_back({name, "file not found"});
      continue;
    }
    cv::Mat image;
    try {
      image = ReadRgbImage(path);
    } catch (const DataError& e) {
      // The reason without the path, which the report already names.
      std::string why = OneLine(e.what());
      const std::string p = path.string();
      if (why.rfind(p + ": ", 0) == 0) why.erase(0, p.size() + 2);
      const size_t at = why.find(" " + p);
      if (at != std::string::npos) why.erase(at, p.size() + 1);
      seen.rejected.push_back({name, why});
      continue;
    }
    AddChessboardView(seen, {name, image}, board);
  }
  return seen;
}

nlohmann::json RejectedJson(const std::vector<RejectedView>& rejected) {
  nlohmann::json j = nlohmann::json::array();
  for (const RejectedView& v : rejected) j.push_back({{"image", v.name}, {"reason", v.reason}});
  return j;
}

void PrintRejected(const std::vector<RejectedView>& rejected) {
  for (const RejectedView& v : rejected)
    std::printf("rejected             %s: %s\n", v.name.c_str(), v.reason.c_str());
}

std::string SymmetricBoardWarning(const ChessboardSpec& board, bool hand_eye) {
  const std::string head = "a " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
                           " board (cols + rows even) looks the same turned by 180 degrees, so its corner 0 "
                           "cannot be told apart from its last corner";
  return head + (hand_eye ? ": views may disagree on the board frame; use an asymmetric board such as 9x6"
                          : " (harmless for intrinsics; hand-eye needs an asymmetric board such as 9x6)");
}

void RegisterCalibrate(CLI::App& app) {
  auto* calibrate =
      app.add_subcommand("calibrate", "Camera intrinsics and hand-eye calibration from chessboard images");
  calibrate->require_subcommand(1);
  RegisterIntrinsics(*calibrate);
  RegisterCalibrateHandEye(*calibrate);
}

}  // namespace graspkit::cli

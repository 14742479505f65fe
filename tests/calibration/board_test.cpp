#include "graspkit/calibration/board.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "error_of.h"

namespace graspkit::calibration {
namespace {

using test::ErrorOf;

TEST(ChessboardSpec, ValidateNamesTheBadField) {
  EXPECT_NO_THROW((ChessboardSpec{9, 6, 0.025}.Validate()));
  EXPECT_NO_THROW((ChessboardSpec{7, 7, 0.02}.Validate()));  // symmetric: allowed (FindChessboard warns)
  EXPECT_EQ(ErrorOf([] {
              ChessboardSpec{1, 6, 0.025}.Validate();
            }),
            "chessboard cols (inner corners along x) must be >= 2, got 1");
  EXPECT_EQ(ErrorOf([] {
              ChessboardSpec{9, 0, 0.025}.Validate();
            }),
            "chessboard rows (inner corners along y) must be >= 2, got 0");
  EXPECT_THROW((ChessboardSpec{9, 6, 0}.Validate()), std::invalid_argument);
  EXPECT_THROW((ChessboardSpec{9, 6, std::nan("")}.Validate()), std::invalid_argument);
}

TEST(ChessboardSpec, SymmetryFollowsTheParityOfColsPlusRows) {
  EXPECT_FALSE((ChessboardSpec{9, 6, 0.02}.symmetric()));
  EXPECT_TRUE((ChessboardSpec{8, 6, 0.02}.symmetric()));
  EXPECT_TRUE((ChessboardSpec{7, 7, 0.02}.symmetric()));
}

TEST(BoardCornerPositions, RowMajorAlongXThenY) {
  const std::vector<Eigen::Vector3d> p = BoardCornerPositions({3, 2, 0.5});
  ASSERT_EQ(p.size(), 6u);
  EXPECT_TRUE(p[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(p[1].isApprox(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_TRUE(p[3].isApprox(Eigen::Vector3d(0, 0.5, 0)));
  EXPECT_TRUE(p[5].isApprox(Eigen::Vector3d(1.0, 0.5, 0)));
}

TEST(ChessboardFromJson, RoundTripsAndIsStrict) {
  const ChessboardSpec b = ChessboardFromJson(ChessboardToJson({9, 6, 0.025}));
  EXPECT_EQ(b.cols, 9);
  EXPECT_EQ(b.rows, 6);
  EXPECT_EQ(b.square_m, 0.025);
  EXPECT_EQ(ErrorOf([] {
              ChessboardFromJson({{"cols", 9}, {"rows", 6}, {"square_m", 0.02}, {"square", 1}});
            }),
            "chessboard: unknown key \"square\"");
  EXPECT_EQ(ErrorOf([] {
              ChessboardFromJson({{"cols", 9}, {"rows", 6}});
            }),
            "chessboard: missing key \"square_m\"");
  EXPECT_EQ(ErrorOf([] {
              ChessboardFromJson({{"cols", 9}, {"rows", 1}, {"square_m", 0.02}});
            }),
            "chessboard rows (inner corners along y) must be >= 2, got 1");
  EXPECT_THROW(ChessboardFromJson({{"cols", 9.5}, {"rows", 6}, {"square_m", 0.02}}), DataError);
  EXPECT_THROW(ChessboardFromJson({{"cols", 9}, {"rows", 6}, {"square_m", -1}}), DataError);
  EXPECT_THROW(ChessboardFromJson(nlohmann::json::array()), DataError);
}

}  // namespace
}  // namespace graspkit::calibration

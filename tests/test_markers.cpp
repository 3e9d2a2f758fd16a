#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "headmotion/error.h"
#include "headmotion/markers.h"
#include "headmotion/motion.h"
#include "headmotion/motion_csv.h"
#include "headmotion/rotation.h"
#include "test_support.h"

using namespace headmotion;
using headmotion::test::TempDir;
using headmotion::test::writeFile;

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string errorOf(const std::function<void()>& f) { return headmotion::test::inputErrorOf(f); }

// Smooth head rotation around identity, up to ~15 degrees per axis.
Eigen::Vector3d trueRotvec(double t) {
    return Eigen::Vector3d(0.20 * std::sin(2 * M_PI * 0.3 * t), 0.25 * std::sin(2 * M_PI * 0.17 * t + 1.0),
                           0.10 * std::cos(2 * M_PI * 0.41 * t));
}

std::string fmt(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

TEST(RotationCsv, AtTheTargetRateValuesComeBackUnchanged) {
    TempDir dir;
    std::string text = "# comment line\ntime,rx,ry,rz\n";
    for (int i = 0; i < 200; ++i) {
        const Eigen::Vector3d r = trueRotvec(i / 100.0);
        text += fmt(i / 100.0) + "," + fmt(r.x()) + "," + fmt(r.y()) + "," + fmt(r.z()) + "\n";
    }
    writeFile(dir.file("r.csv"), text);
    const MotionTrack rows = readMotionCsv(dir.file("r.csv"));
    const MotionTrack m = onFrameGrid(rows);
    ASSERT_EQ(m.frames(), 200);
    EXPECT_EQ(m.rate, 100);
    EXPECT_EQ(m.validFrames(), 200);
    EXPECT_EQ(m.rotvec, rows.rotvec) << "rows on the grid keep their values exactly";
    for (int i = 0; i < 200; ++i) EXPECT_LT((m.rotvec.col(i) - trueRotvec(i / 100.0)).norm(), 1e-8);
    // loadMotion picks the rotation reader from the header.
    const MotionTrack viaLoad = loadMotion(dir.file("r.csv"));
    EXPECT_EQ((viaLoad.rotvec - m.rotvec).norm(), 0.0);
}

TEST(RotationCsv, OtherSteadyRateIsResampledTo100Hz) {
    TempDir dir;
    // Constant angular velocity about a fixed axis: slerp reproduces it exactly.
    const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -1).normalized();
    std::string text = "time, rx, ry, rz\n";
    for (int i = 0; i < 60; ++i) {
        const Eigen::Vector3d r = axis * (0.02 * i - 0.5);
        text += fmt(i / 30.0) + ", " + fmt(r.x()) + ", " + fmt(r.y()) + ", " + fmt(r.z()) + "\n";
    }
    writeFile(dir.file("r30.csv"), text);
    const MotionTrack m = loadMotion(dir.file("r30.csv"));
    EXPECT_EQ(m.rate, 100);
    EXPECT_EQ(m.frames(), 200);  // 60 frames at 30 fps = 2 s
    for (int k = 0; k < m.frames(); ++k) {
        const double t = std::min(k / 100.0, 59 / 30.0);
        EXPECT_LT((m.rotvec.col(k) - axis * (0.02 * 30 * t - 0.5)).norm(), 1e-7) << k;
    }
}

TEST(RotationCsv, NaNIsAnErrorNamingLineAndField) {
    TempDir dir;
    writeFile(dir.file("nan.csv"), "time,rx,ry,rz\n0,0,0,0\n0.01,0.1,0.2,0.3\n0.02,0.1,nan,0.3\n");
    const std::string msg = errorOf([&] { loadMotion(dir.file("nan.csv")); });
    EXPECT_NE(msg.find(dir.file("nan.csv") + ":line 4, field 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ry"), std::string::npos) << msg;

    writeFile(dir.file("t.csv"), "time,rx,ry,rz\n0,0,0,0\n0.01,0,0,0\n0.01,0,0,0\n");
    const std::string t = errorOf([&] { loadMotion(dir.file("t.csv")); });
    EXPECT_NE(t.find(dir.file("t.csv") + ":line 4, field 1"), std::string::npos) << t;
    EXPECT_NE(t.find("does not increase"), std::string::npos) << t;

    const std::string span = errorOf([&] { onFrameGrid(parseMotionCsv("time,rx,ry,rz\n0,0,0,0\n1e12,0,0,0\n", "span.csv")); });
    EXPECT_NE(span.find("span.csv"), std::string::npos) << span;
    EXPECT_NE(span.find("48 hours"), std::string::npos) << span;
}

// The one reader keeps the rows as they are; onFrameGrid (what loadMotion applies) puts one
// take's rows on the grid and masks the frames around a row without a measurement.
TEST(RotationCsv, RowsAsReadAndOnTheFrameGrid) {
    const MotionTrack rows = parseMotionCsv("Time, RX, ry, \"rz\", valid\n0.5,0,0,0,1\n0.53,0.3,0,0,1\n0.56,nan,0,0,0\n0.59,0.9,0,0,1\n0.62,0.9,0,0,1\n", "h.csv");
    EXPECT_EQ(rows.rate, 0) << "rows as read";
    EXPECT_EQ(rows.time, (std::vector<double>{0.5, 0.53, 0.56, 0.59, 0.62})) << "headers by name, case and spaces ignored";
    const MotionTrack grid = onFrameGrid(rows);
    EXPECT_EQ(grid.rate, 100);
    ASSERT_EQ(grid.frames(), 15);  // 0.5 s to 0.65 s in 10 ms steps
    for (Eigen::Index k = 0; k < grid.frames(); ++k) EXPECT_EQ(grid.time[std::size_t(k)], 0.5 + double(k) / 100) << k;
    EXPECT_NEAR(grid.rotvec(0, 3), 0.3, 1e-12);
    EXPECT_NEAR(grid.rotvec(0, 1), 0.1, 1e-9) << "slerp between the rows";
    for (Eigen::Index k = 4; k < 9; ++k) EXPECT_EQ(grid.valid[std::size_t(k)], 0) << "next to the masked row: " << k;
    EXPECT_EQ(grid.validFrames(), 10);
    EXPECT_FALSE(grid.hasSpeaking);
    // Rows of several takes are the caller's to refuse (readMotionCsv(path, Takes::one) does).
    const MotionTrack two = parseMotionCsv("time,rx,ry,rz,take\n0,0,0,0,0\n0,0,0,0,1\n", "two.csv");
    EXPECT_THROW(onFrameGrid(two), std::invalid_argument);
    EXPECT_EQ(errorOf([] { parseMotionCsv("time,rx,ry,rz,take\n0,0,0,0,0\n0,0,0,0,1\n", "two.csv", Takes::one); }),
              "two.csv:line 3, field 5: holds rows of several takes; give one take's motion");
}

TEST(Markers, KabschIsAProperRotationEvenForReflectedData) {
    std::mt19937 gen(5);
    std::normal_distribution<double> n;
    Eigen::Matrix3Xd from(3, 6);
    for (int i = 0; i < 6; ++i) from.col(i) = Eigen::Vector3d(n(gen), n(gen), n(gen));
    from.colwise() -= from.rowwise().mean();
    const Eigen::Matrix3d r = matrixFromRotvec({0.3, -1.2, 0.8});
    EXPECT_LT((kabschRotation(from, r * from) - r).norm(), 1e-12);
    Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity();
    mirror(0, 0) = -1;
    const Eigen::Matrix3d k = kabschRotation(from, mirror * from);
    EXPECT_NEAR(k.determinant(), 1.0, 1e-12);
    EXPECT_LT((k.transpose() * k - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(Markers, RigidMarkerSetWithNoiseAndGapsIsRecoveredWithinHalfADegree) {
    std::mt19937 gen(6);
    std::normal_distribution<double> noise(0.0, 0.2);  // mm, typical optical mocap jitter
    // Four markers on a head band / cap (mm, about 100 mm from the centre), not coplanar.
    Eigen::Matrix3Xd shape(3, 4);
    shape << 95, -95, 0, 15,  //
        25, 30, 120, -40,     //
        80, 75, 55, 135;
    const int rows = 1000;  // 10 s at 100 Hz
    std::string text = "time,m1_x,m1_y,m1_z,m2_x,m2_y,m2_z,m3_x,m3_y,m3_z,m4_x,m4_y,m4_z\n";
    for (int i = 0; i < rows; ++i) {
        const double t = i / 100.0;
        const Eigen::Matrix3d r = matrixFromRotvec(trueRotvec(t));
        const Eigen::Vector3d shift(5 * std::sin(t), 1000 + 3 * t, -2 * std::cos(0.5 * t));
        text += fmt(t);
        for (int m = 0; m < 4; ++m) {
            const Eigen::Vector3d p = r * shape.col(m) + shift + Eigen::Vector3d(noise(gen), noise(gen), noise(gen));
            const bool shortGap = m == 1 && i >= 200 && i < 205;               // 50 ms: interpolated
            const bool longGap = (m == 0 || m == 2) && i >= 500 && i < 530;    // 300 ms on two markers: masked
            for (int a = 0; a < 3; ++a) text += "," + ((shortGap || longGap) ? std::string("nan") : fmt(p[a]));
        }
        text += "\n";
    }
    TempDir dir;
    writeFile(dir.file("markers.csv"), text);
    const MarkerMotion mm = readMarkerMotion(dir.file("markers.csv"));
    const MotionTrack& m = mm.track;
    EXPECT_EQ(mm.markers, 4);
    EXPECT_NEAR(mm.inputRate, 100, 1e-6);
    ASSERT_EQ(m.frames(), rows);
    EXPECT_EQ(mm.maskedRows, 30);
    EXPECT_EQ(m.validFrames(), rows - 30);
    for (int i = 500; i < 530; ++i) EXPECT_EQ(m.valid[std::size_t(i)], 0) << i;

    // Gaps: marker 2's short one interpolated, the long ones on markers 1 and 3 reported.
    ASSERT_EQ(mm.gaps.size(), 3u);
    int interpolated = 0;
    for (const MarkerGap& g : mm.gaps) {
        interpolated += g.interpolated;
        if (!g.interpolated) {
            EXPECT_EQ(g.rows, 30);
            EXPECT_NEAR(g.startSeconds, 5.0, 1e-9);
            EXPECT_EQ(g.firstLine, 502);
            EXPECT_NE(describe(g).find("not interpolated"), std::string::npos);
        } else {
            EXPECT_EQ(g.marker, 1);
            EXPECT_EQ(g.rows, 5);
        }
    }
    EXPECT_EQ(interpolated, 1);

    // Expected: the true rotations relative to their mean orientation (world axes here, since
    // the reference shape sits at about the mean pose and the motion is around identity).
    std::vector<Eigen::Quaterniond> truth;
    std::vector<uint8_t> valid;
    for (int i = 0; i < rows; ++i) {
        truth.push_back(quatFromRotvec(trueRotvec(i / 100.0)));
        valid.push_back(m.valid[std::size_t(i)]);
    }
    const Eigen::Quaterniond mean = meanOrientation(truth, valid);
    double worst = 0;
    for (int i = 0; i < rows; ++i) {
        if (!m.valid[std::size_t(i)]) continue;
        const Eigen::Quaterniond expected = truth[std::size_t(i)] * mean.conjugate();
        worst = std::max(worst, angleBetween(quatFromRotvec(m.rotvec.col(i)), expected));
    }
    EXPECT_LT(worst, 0.5 * kDeg) << "worst error " << worst / kDeg << " deg";
    // Frame-to-frame rotations do not depend on any reference: compare them too.
    for (int i = 1; i < rows; i += 37) {
        if (!m.valid[std::size_t(i)] || !m.valid[0]) continue;
        const double got = angleBetween(quatFromRotvec(m.rotvec.col(0)), quatFromRotvec(m.rotvec.col(i)));
        const double want = angleBetween(truth[0], truth[std::size_t(i)]);
        EXPECT_NEAR(got, want, 0.5 * kDeg);
    }
    // loadMotion treats a CSV without rx,ry,rz as markers.
    EXPECT_EQ(loadMotion(dir.file("markers.csv")).validFrames(), rows - 30);
}

TEST(Markers, FewerThanThreeMarkersIsAnError) {
    TempDir dir;
    writeFile(dir.file("two.csv"), "time,ax,ay,az,bx,by,bz\n0,1,2,3,4,5,6\n0.01,1,2,3,4,5,6\n");
    const std::string msg = errorOf([&] { readMarkerCsv(dir.file("two.csv")); });
    EXPECT_NE(msg.find(dir.file("two.csv") + ":line 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("only 2 marker"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at least 3"), std::string::npos) << msg;

    writeFile(dir.file("odd.csv"), "time,ax,ay,az,bx,by,bz,cx,cy\n0,1,2,3,4,5,6,7,8\n");
    EXPECT_NE(errorOf([&] { readMarkerCsv(dir.file("odd.csv")); }).find("multiple of 3"), std::string::npos);

    // Collinear markers have no defined rotation.
    writeFile(dir.file("line.csv"), "time,ax,ay,az,bx,by,bz,cx,cy,cz\n0,0,0,0,1,0,0,2,0,0\n0.01,0,0,0,1,0,0,2,0,0\n");
    EXPECT_NE(errorOf([&] { readMarkerCsv(dir.file("line.csv")); }).find("collinear"), std::string::npos);
}

TEST(Motion, AlignDurationsReportsMismatchOverATenthOfASecond) {
    const Alignment a = alignDurations(68.80, 68.83);
    EXPECT_FALSE(a.mismatchReported);
    EXPECT_NEAR(a.commonSeconds, 68.80, 1e-12);
    EXPECT_NEAR(a.mismatchSeconds, 0.03, 1e-9);
    const Alignment b = alignDurations(70.0, 68.83);
    EXPECT_TRUE(b.mismatchReported);
    EXPECT_NEAR(b.commonSeconds, 68.83, 1e-12);
    EXPECT_NE(describe(b).find("68.83"), std::string::npos);

    const MotionTrack t = gridTrack(Eigen::Matrix3Xd::Random(3, 100), 100, 0.5, "t");
    const MotionTrack trimmed = trimFrames(t, 40);
    EXPECT_EQ(trimmed.frames(), 40);
    EXPECT_EQ(trimmed.valid.size(), 40u);
    EXPECT_EQ(trimmed.speaking.size(), 40u);
    EXPECT_EQ(trimmed.take.size(), 40u);
    EXPECT_EQ(trimmed.time.size(), 40u);
    EXPECT_EQ(trimmed.time.back(), 0.5 + 39 / 100.0);
    EXPECT_EQ((trimmed.rotvec - t.rotvec.leftCols(40)).norm(), 0.0);
    EXPECT_EQ(trimFrames(t, 500).frames(), 100);
}

TEST(RotationCsv, ValidColumnRoundTripsThroughWriteMotionCsv) {
    Eigen::Matrix3Xd rotvec(3, 50);
    for (int i = 0; i < 50; ++i) rotvec.col(i) = trueRotvec(i / 100.0);
    MotionTrack t = gridTrack(rotvec, 100, 0.0, "t");
    for (int i = 20; i < 25; ++i) t.valid[std::size_t(i)] = 0;
    TempDir dir;
    writeMotionCsv(dir.file("m.csv"), t);
    std::vector<std::string> notes;
    const MotionTrack back = loadMotion(dir.file("m.csv"), "Head", "", 100, &notes);
    ASSERT_EQ(back.frames(), 50);
    EXPECT_EQ(back.validFrames(), 45);
    EXPECT_EQ(back.valid[22], 0);
    for (int i = 0; i < 50; ++i)
        if (back.valid[std::size_t(i)]) {
            EXPECT_LT((back.rotvec.col(i) - t.rotvec.col(i)).norm(), 1e-9) << i;
        }
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("5 of 50 frames masked"), std::string::npos) << notes[0];
    EXPECT_THROW(loadMotion(dir.file("m.csv"), "Neck"), UsageError);
}

// The one head-motion CSV dialect (motion_csv.h): each older dialect is read with the same
// meaning by both readers, and writeMotionCsv writes what it read.
TEST(MotionCsv, ReadsTheMotionCommandsDialect) {
    TempDir dir;
    // `headmotion motion` before the dialect was one: time,rx,ry,rz,valid, NaN in a masked row.
    writeFile(dir.file("motion.csv"), "time,rx,ry,rz,valid\n0,0.1,0.2,0.3,1\n0.01,nan,nan,nan,0\n0.02,0.4,0.5,0.6,1\n");
    const MotionTrack m = readMotionCsv(dir.file("motion.csv"));
    ASSERT_EQ(m.frames(), 3);
    EXPECT_TRUE(m.hasValid);
    EXPECT_FALSE(m.hasSpeaking);
    EXPECT_EQ(m.valid, (FrameMask{1, 0, 1}));
    EXPECT_EQ(m.speaking, (FrameMask{1, 1, 1})) << "no speaking column: every frame speaks";
    EXPECT_EQ(m.rotvec.col(1), Eigen::Vector3d::Zero()) << "a masked row reads as 0";
    EXPECT_EQ(m.rotvec(2, 2), 0.6);
    const MotionTrack t = loadMotion(dir.file("motion.csv"));
    EXPECT_EQ(t.valid, (std::vector<uint8_t>{1, 0, 1})) << "loadMotion gives valid the same meaning";
    // NaN in a measured row is still an error naming the place.
    writeFile(dir.file("bad.csv"), "time,rx,ry,rz,valid\n0,0.1,0.2,0.3,1\n0.01,nan,0,0,1\n");
    EXPECT_EQ(errorOf([&] { readMotionCsv(dir.file("bad.csv")); }), dir.file("bad.csv") + ":line 3, field 2: rx is NaN");
    writeFile(dir.file("flag.csv"), "time,rx,ry,rz,valid\n0,0.1,0.2,0.3,2\n");
    EXPECT_EQ(errorOf([&] { readMotionCsv(dir.file("flag.csv")); }), dir.file("flag.csv") + ":line 2, field 5: valid must be 0 or 1");
}

TEST(MotionCsv, ReadsTheExperimentsDialect) {
    TempDir dir;
    // An experiment's predictions before the dialect was one: time,rx,ry,rz,speaking,take.
    writeFile(dir.file("pred.csv"), "time,rx,ry,rz,speaking,take\n0,0.1,0,0,1,0\n0.01,0.2,0,0,0,0\n0,0.3,0,0,1,1\n");
    const MotionTrack m = readMotionCsv(dir.file("pred.csv"));
    ASSERT_EQ(m.frames(), 3);
    EXPECT_FALSE(m.hasValid);
    EXPECT_EQ(m.valid, (FrameMask{1, 1, 1})) << "no valid column: every frame is measured";
    EXPECT_EQ(m.speaking, (FrameMask{1, 0, 1}));
    EXPECT_EQ(m.take, (std::vector<int>{0, 0, 1}));
    // loadMotion reads one take's rows (speaking is not motion and is left to the caller) and
    // says so when the file holds several.
    writeFile(dir.file("one.csv"), "time,rx,ry,rz,speaking,take\n0,0.1,0,0,1,2\n0.01,0.2,0,0,0,2\n");
    const MotionTrack one = loadMotion(dir.file("one.csv"));
    ASSERT_EQ(one.frames(), 2);
    EXPECT_EQ(one.rotvec(0, 1), 0.2);
    EXPECT_EQ(errorOf([&] { loadMotion(dir.file("pred.csv")); }),
              dir.file("pred.csv") + ":line 4, field 6: holds rows of several takes; give one take's motion");
}

TEST(MotionCsv, WritesEveryColumnItHoldsAndAGridTrackWritesTheMotionCommandsColumns) {
    TempDir dir;
    MotionTrack m;
    m.time = {0.0, 0.01, 0.0};
    m.rotvec = Eigen::MatrixXd::Zero(3, 3);
    m.rotvec(1, 2) = -0.25;
    m.valid = {1, 0, 1};
    m.speaking = {0, 1, 1};
    m.take = {0, 0, 3};
    m.hasValid = m.hasSpeaking = m.hasTake = true;
    writeMotionCsv(dir.file("all.csv"), m);
    EXPECT_EQ(test::readFile(dir.file("all.csv")).substr(0, 33), "time,rx,ry,rz,valid,speaking,take");
    const MotionTrack back = readMotionCsv(dir.file("all.csv"));
    EXPECT_EQ(back.valid, m.valid);
    EXPECT_EQ(back.speaking, m.speaking);
    EXPECT_EQ(back.take, m.take);
    EXPECT_EQ(back.rotvec, m.rotvec);
    EXPECT_EQ(rowsOfTake(back, 3).valid, (FrameMask{1}));

    MotionTrack t = gridTrack(Eigen::Matrix3Xd::Constant(3, 4, 0.125), 100, 0.0, "t");
    t.valid = {1, 1, 0, 1};
    writeMotionCsv(dir.file("t.csv"), t);
    EXPECT_EQ(test::readFile(dir.file("t.csv")).substr(0, 20), "time,rx,ry,rz,valid\n");
    const MotionTrack fromGrid = readMotionCsv(dir.file("t.csv"));
    EXPECT_TRUE(fromGrid.hasValid);
    EXPECT_FALSE(fromGrid.hasSpeaking);
    EXPECT_EQ(fromGrid.rate, 0) << "rows as read";
    EXPECT_EQ(fromGrid.valid, (FrameMask{1, 1, 0, 1}));
    EXPECT_EQ(fromGrid.time, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
}

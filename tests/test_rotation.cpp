#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "headmotion/rotation.h"

using namespace headmotion;

namespace {

// Written out by hand so the tests do not check the library against itself.
Eigen::Matrix3d rx(double a) {
    Eigen::Matrix3d m;
    m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    return m;
}
Eigen::Matrix3d ry(double a) {
    Eigen::Matrix3d m;
    m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
    return m;
}
Eigen::Matrix3d rz(double a) {
    Eigen::Matrix3d m;
    m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    return m;
}
Eigen::Matrix3d byAxis(char axis, double a) { return axis == 'X' ? rx(a) : axis == 'Y' ? ry(a) : rz(a); }

Eigen::Quaterniond randomQuat(std::mt19937& gen) {
    std::normal_distribution<double> n;
    Eigen::Quaterniond q(n(gen), n(gen), n(gen), n(gen));
    return q.normalized();
}

}  // namespace

TEST(Rotation, RotvecQuaternionRoundTripAllAngles) {
    std::mt19937 gen(1);
    std::normal_distribution<double> n;
    for (double angle : {0.0, 1e-12, 1e-7, 1e-3, 0.5, 2.0, 3.1, M_PI - 1e-9}) {
        for (int i = 0; i < 20; ++i) {
            const Eigen::Vector3d axis = Eigen::Vector3d(n(gen), n(gen), n(gen)).normalized();
            const Eigen::Vector3d r = angle * axis;
            const Eigen::Vector3d back = rotvecFromQuat(quatFromRotvec(r));
            EXPECT_LT((back - r).norm(), 1e-12 + 1e-12 * angle) << "angle " << angle;
            // The quaternion rotates a vector as the axis-angle formula says.
            const Eigen::Matrix3d m = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
            EXPECT_LT((matrixFromRotvec(r) - m).norm(), 1e-12);
            EXPECT_LT((rotvecFromMatrix(m) - r).norm(), 1e-9);
        }
    }
    // q and -q are the same rotation.
    const Eigen::Quaterniond q = quatFromRotvec({0.3, -0.2, 0.1});
    Eigen::Quaterniond mq;
    mq.coeffs() = -q.coeffs();
    EXPECT_LT((rotvecFromQuat(mq) - Eigen::Vector3d(0.3, -0.2, 0.1)).norm(), 1e-14);
}

TEST(Rotation, EulerSixOrdersMatchHandWrittenProductAndInvert) {
    std::mt19937 gen(2);
    std::uniform_real_distribution<double> u(-M_PI, M_PI), mid(-M_PI / 2 + 0.01, M_PI / 2 - 0.01);
    for (const char* name : kEulerOrderNames) {
        const EulerOrder order = eulerOrder(name);
        EXPECT_EQ(eulerOrderName(order), name);
        for (int i = 0; i < 200; ++i) {
            const Eigen::Vector3d a(u(gen), mid(gen), u(gen));
            const Eigen::Matrix3d expected = byAxis(name[0], a[0]) * byAxis(name[1], a[1]) * byAxis(name[2], a[2]);
            const Eigen::Matrix3d m = matrixFromEuler(a, order);
            ASSERT_LT((m - expected).norm(), 1e-12) << name;
            const Eigen::Vector3d back = eulerFromMatrix(m, order);
            EXPECT_LT((back - a).norm(), 1e-9) << name;
        }
        // Gimbal lock still gives angles that rebuild the same matrix.
        const Eigen::Vector3d locked(0.4, M_PI / 2, -0.3);
        const Eigen::Matrix3d m = matrixFromEuler(locked, order);
        EXPECT_LT((matrixFromEuler(eulerFromMatrix(m, order), order) - m).norm(), 1e-9) << name;
    }
    EXPECT_THROW(eulerOrder("XXY"), std::invalid_argument);
    EXPECT_THROW(eulerOrder("AB"), std::invalid_argument);
}

TEST(Rotation, SlerpResampling30To100IsExactOnConstantAngularVelocity) {
    const Eigen::Quaterniond start = quatFromRotvec({0.2, -0.5, 0.3});
    const Eigen::Vector3d omega = Eigen::Vector3d(0.3, 1.0, -0.4).normalized() * 2.5;  // rad/s
    auto truth = [&](double t) { return start * quatFromRotvec(omega * t); };
    const int frames = 90;  // 3 s at 30 fps
    std::vector<Eigen::Quaterniond> q30;
    for (int i = 0; i < frames; ++i) {
        Eigen::Quaterniond q = truth(i / 30.0);
        if (i % 3 == 1) q.coeffs() = -q.coeffs();  // hemisphere flips must not matter
        q30.push_back(q);
    }
    const auto q100 = resampleSlerp(q30, 30.0, 100.0);
    ASSERT_EQ(Eigen::Index(q100.size()), resampledFrameCount(frames, 30, 100));
    EXPECT_EQ(q100.size(), 300u);
    for (std::size_t k = 0; k < q100.size(); ++k) {
        const double t = k / 100.0;
        if (t > (frames - 1) / 30.0) {
            EXPECT_LT(angleBetween(q100[k], q30.back()), 1e-12);  // held past the last frame
            continue;
        }
        EXPECT_LT(angleBetween(q100[k], truth(t)), 1e-9) << "frame " << k;
        if (k > 0) {
            EXPECT_GE(q100[k].coeffs().dot(q100[k - 1].coeffs()), 0.0);
        }
    }
}

TEST(Rotation, ResampledFrameCountOfTheRealTakeShape) {
    EXPECT_EQ(resampledFrameCount(2065, 30.0, 100.0), 6883);
    EXPECT_EQ(resampledFrameCount(2065, 1.0 / 0.03333333333333333, 100.0), 6883);
    EXPECT_EQ(resampledFrameCount(500, 100.0, 100.0), 500);
    EXPECT_EQ(resampledFrameCount(0, 30.0, 100.0), 0);
}

TEST(Rotation, TimeStampedResamplingMatchesRateResampling) {
    std::mt19937 gen(3);
    std::vector<Eigen::Quaterniond> q;
    std::vector<double> times;
    Eigen::Quaterniond cur = randomQuat(gen);
    for (int i = 0; i < 50; ++i) {
        q.push_back(cur);
        times.push_back(i / 25.0);
        cur = cur * quatFromRotvec({0.05, 0.02 * std::sin(i), -0.03});
    }
    const auto byRate = resampleSlerp(q, 25, 100);
    std::vector<double> out;
    for (std::size_t k = 0; k < byRate.size(); ++k) out.push_back(k / 100.0);
    const auto byTime = resampleSlerpAt(times, q, out);
    ASSERT_EQ(byTime.size(), byRate.size());
    for (std::size_t k = 0; k < out.size(); ++k) EXPECT_LT(angleBetween(byTime[k], byRate[k]), 1e-12);
}

TEST(Rotation, MeanOrientationOfSymmetricSpreadIsTheCentre) {
    std::mt19937 gen(4);
    std::normal_distribution<double> n(0.0, 0.2);
    const Eigen::Quaterniond centre = quatFromRotvec({0.4, 1.1, -0.7});
    std::vector<Eigen::Quaterniond> q;
    for (int i = 0; i < 100; ++i) {
        const Eigen::Vector3d r(n(gen), n(gen), n(gen));
        Eigen::Quaterniond a = centre * quatFromRotvec(r), b = centre * quatFromRotvec(-r);
        if (i % 2) a.coeffs() = -a.coeffs();  // sign-free
        q.push_back(a);
        q.push_back(b);
    }
    EXPECT_LT(angleBetween(meanOrientation(q), centre), 1e-9);

    // Masked frames are left out: an outlier marked invalid does not move the mean.
    std::vector<uint8_t> valid(q.size(), 1);
    q.push_back(quatFromRotvec({2.0, 0, 0}));
    valid.push_back(0);
    EXPECT_LT(angleBetween(meanOrientation(q, valid), centre), 1e-9);
    EXPECT_GT(angleBetween(meanOrientation(q), centre), 1e-4);

    // Relative rotation vectors are log(mean^-1 q) in the mean's own frame.
    const Eigen::Vector3d r(0.1, -0.05, 0.2);
    const Eigen::Matrix3Xd rel = relativeRotvecs({centre * quatFromRotvec(r)}, centre);
    EXPECT_LT((rel.col(0) - r).norm(), 1e-12);
}

TEST(Rotation, SlerpIsShortestPathAndAccurateForTinySteps) {
    const Eigen::Quaterniond a = quatFromRotvec({0.1, 0.2, 0.3});
    const Eigen::Quaterniond b = a * quatFromRotvec({1e-9, 0, 0});
    Eigen::Quaterniond nb;
    nb.coeffs() = -b.coeffs();
    const Eigen::Quaterniond mid = slerp(a, nb, 0.5);
    EXPECT_LT(angleBetween(mid, a * quatFromRotvec({0.5e-9, 0, 0})), 1e-15);
    EXPECT_LT(angleBetween(slerp(a, b, 0.0), a), 1e-15);
    EXPECT_LT(angleBetween(slerp(a, b, 1.0), b), 1e-15);
}

#include "kdl_ik.h"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

namespace graspkit::bench {
namespace {

KDL::Frame ToKdl(const Eigen::Isometry3d& X) {
  KDL::Frame F;
  for (int i = 0; i < 3; ++i) {
    F.p(i) = X.translation()[i];
    for (int j = 0; j < 3; ++j) F.M(i, j) = X.linear()(i, j);
  }
  return F;
}

KDL::Chain MakeChain(const RobotModel& model) {
  KDL::Chain chain;
  for (const DhRow& r : model.dh()) {
    chain.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(r.a, r.alpha, r.d, r.theta_offset)));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), ToKdl(model.X_FT())));
  return chain;
}

KDL::JntArray ToKdl(const JointVector& q) {
  KDL::JntArray a(6);
  for (int i = 0; i < 6; ++i) a(i) = q[i];
  return a;
}

}  // namespace

// Member order matters: the solvers keep references to the chain and to each other.
struct KdlIk::Impl {
  Impl(const RobotModel& model, int max_iterations, double eps)
      : chain(MakeChain(model)),
        fk(chain),
        ik_vel(chain),
        ik(chain, ToKdl(model.lower_limits()), ToKdl(model.upper_limits()), fk, ik_vel,
           static_cast<unsigned int>(max_iterations), eps),
        seed(6),
        out(6) {}
  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainIkSolverVel_pinv ik_vel;
  KDL::ChainIkSolverPos_NR_JL ik;
  KDL::JntArray seed, out;
};

KdlIk::KdlIk(const RobotModel& model, int max_iterations, double eps)
    : impl_(std::make_unique<Impl>(model, max_iterations, eps)) {}

KdlIk::~KdlIk() = default;

bool KdlIk::Solve(const Eigen::Isometry3d& X_BT, const JointVector& q_seed, JointVector* q) {
  for (int i = 0; i < 6; ++i) impl_->seed(i) = q_seed[i];
  const int rc = impl_->ik.CartToJnt(impl_->seed, ToKdl(X_BT), impl_->out);
  for (int i = 0; i < 6; ++i) (*q)[i] = impl_->out(i);
  return rc >= 0;
}

Eigen::Isometry3d KdlIk::ForwardKinematics(const JointVector& q) const {
  KDL::Frame F;
  impl_->fk.JntToCart(ToKdl(q), F);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    X.translation()[i] = F.p(i);
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = F.M(i, j);
  }
  return X;
}

}  // namespace graspkit::bench

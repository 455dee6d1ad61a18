// The 200 Hz step allocates nothing after set-up: forward kinematics, every Jacobian, the
// distances and the collision world's run-time calls. The binary counts heap allocations by
// interposing malloc, calloc and realloc (operator new, Eigen and the C library all end up
// there; under a sanitizer, through its allocator hook), armed only around the code under
// test; Eigen's own guard is switched on as well, which asserts in builds with assertions.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "humanoid_fixture.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/distance.h"
#include "pointguard/control/kinematics.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define POINTGUARD_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define POINTGUARD_SANITIZER_ALLOCATOR 1
#endif
#endif

namespace {
thread_local bool g_armed = false;
thread_local long g_allocations = 0;
void CountIfArmed() {
  if (g_armed) ++g_allocations;
}
}  // namespace

#if defined(POINTGUARD_SANITIZER_ALLOCATOR)
// Under ASan or TSan the sanitizer owns malloc, and replacing it stops the runtime before main
// (asan_posix.cpp "tsd_key_inited"); its allocator calls this hook on every allocation
// (malloc, calloc, realloc, operator new) instead.
#include <sanitizer/allocator_interface.h>
namespace {
void CountingHook(const volatile void*, size_t) { CountIfArmed(); }
[[maybe_unused]] const int kHookInstalled = __sanitizer_install_malloc_and_free_hooks(CountingHook, nullptr);
}  // namespace
#else
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* pointer, size_t size);
}

extern "C" {
void* malloc(size_t size) noexcept {
  CountIfArmed();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) noexcept {
  CountIfArmed();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, size_t size) noexcept {
  CountIfArmed();
  return __libc_realloc(pointer, size);
}
}
#endif

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// Counts the heap allocations made while it is alive; with `eigen_guard`, Eigen's runtime
// malloc guard is engaged too.
class AllocationCounter {
 public:
  explicit AllocationCounter(bool eigen_guard = true) {
    g_allocations = 0;
    g_armed = true;
    Eigen::internal::set_is_malloc_allowed(!eigen_guard);
  }
  ~AllocationCounter() { Stop(); }
  long Stop() {
    Eigen::internal::set_is_malloc_allowed(true);
    g_armed = false;
    return g_allocations;
  }
};

TEST(NoAllocation, CounterSeesAnAllocation) {
  AllocationCounter counter;
  auto* volatile p = new std::vector<int>(100);
  const long count = counter.Stop();
  delete p;
  EXPECT_GE(count, 2) << "the counter must see operator new (the vector and its buffer)";
}

TEST(NoAllocation, CounterSeesAnEigenAllocation) {
  AllocationCounter counter(/*eigen_guard=*/false);
  Eigen::VectorXd v = Eigen::VectorXd::Ones(100);
  const long count = counter.Stop();
  EXPECT_EQ(v.sum(), 100.0);
  EXPECT_GE(count, 1) << "the counter must see Eigen's heap allocations";
}

TEST(NoAllocation, ControlStepAllocatesNothingAfterSetUp) {
  // Set-up: everything that may allocate.
  const RobotModel& model = testing::Humanoid();
  const int n = model.num_joints();
  KinematicsWorkspace ws(model);
  CollisionWorld world(model);
  const Primitive object = Primitive::MakeCapsule({{0, 0, -0.12}, {0.2, 0, -0.12}, 0.03});
  const int held = world.AddSegment("held_object", model.JointIndex("r_wrist_yaw"), std::span(&object, 1));
  const int gaze = world.AddSegment("gaze", kWorld, std::span(&object, 1));
  world.AddPair(held, model.SegmentIndex("l_forearm"));
  const std::vector<SegmentPair> gaze_pairs = {{model.SegmentIndex("r_hand"), gaze}};
  CollisionReport report(64), gaze_report(4);
  Eigen::Matrix3Xd J_right(3, n), J_left(3, n);
  Eigen::MatrixXd J_near(64, static_cast<Eigen::Index>(model.avoidance_joints().size()));
  const BodyPoint& right_tip = model.points()[static_cast<size_t>(model.PointIndex("r_hand_tip"))];
  const BodyPoint& left_tip = model.points()[static_cast<size_t>(model.PointIndex("l_hand_tip"))];
  const BodyPoint& camera = model.points()[static_cast<size_t>(model.PointIndex("camera"))];
  std::mt19937_64 rng(1);
  std::vector<VectorXd> configurations;
  for (int i = 0; i < 200; ++i) configurations.push_back(testing::RandomConfiguration(model, rng));
  double checksum = 0.0;

  AllocationCounter counter;
  for (const VectorXd& q : configurations) {
    ForwardKinematics(model, q, ws);
    const Vector3d p_camera = ws.PointInWorld(camera);
    const Vector3d p_right = ws.PointInWorld(right_tip);
    world.SetPrimitive(gaze, 0, Primitive::MakeCapsule({p_camera, p_right + Vector3d(0.3, 0, 0), 0.05}));
    world.SetEnabled(gaze, q[0] > 0.0);
    Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
    X_BS.translation().x() = 0.01 * q[1];
    world.SetSegmentPose(model.SegmentIndex("r_foot"), X_BS);
    world.UpdatePoses(ws);
    world.Evaluate(model.parameters().d_a * 5.0, report);
    world.Evaluate(gaze_pairs, model.parameters().d_a, gaze_report);
    PointJacobian(model, ws, right_tip.link, p_right, J_right);
    PointJacobian(model, ws, left_tip.link, ws.PointInWorld(left_tip), J_left);
    const SegmentDistance& c = report.closest;
    for (size_t k = 0; k < report.near().size(); ++k) {
      const SegmentDistance& d = report.near()[k];
      RelativeNormalJacobian(model, ws, d.link_a, d.p_WA, d.link_b, d.p_WB, d.nhat_BA_W, model.avoidance_joints(),
                             J_near.row(static_cast<Eigen::Index>(k)));
    }
    const SignedDistance s = CapsuleCapsuleDistance({p_camera, p_right, 0.05}, {c.p_WA, c.p_WB, 0.02});
    checksum += c.distance + J_right.sum() + J_left.sum() + J_near.sum() + s.distance +
                SphereSphereDistance({p_camera, 0.1}, {p_right, 0.1}).distance +
                SphereCapsuleDistance({p_camera, 0.1}, {c.p_WA, c.p_WB, 0.02}).distance;
  }
  const long allocations = counter.Stop();
  EXPECT_EQ(allocations, 0) << "the control step must not allocate after set-up";
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace pointguard::control

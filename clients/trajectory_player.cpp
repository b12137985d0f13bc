#include "clients/trajectory_player.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gaitopt::clients {

TrajectoryPlayer::TrajectoryPlayer(const gaitopt::GaitTrajectory& g)
    : period_(g.period()), stance_(g.stance()), joints_(g.actuated_joint_names()) {
  if (g.samples().size() < 2) throw std::invalid_argument("the trajectory has no samples");
  if (!(period_ > 0.0)) throw std::invalid_argument("the trajectory's period is not positive");
  const std::size_t na = joints_.size();
  mirror_.resize(na);
  for (std::size_t j = 0; j < na; ++j) mirror_[j] = static_cast<int>(j);
  auto index = [&](const std::string& name) {
    const auto it = std::find(joints_.begin(), joints_.end(), name);
    if (it == joints_.end())
      throw std::invalid_argument("mirror map names " + name + ", not an actuated joint");
    return static_cast<int>(it - joints_.begin());
  };
  for (const gaitopt::MirrorPair& p : g.mirror()) {
    const int l = index(p.left()), r = index(p.right());
    mirror_[l] = r;
    mirror_[r] = l;
  }
  sign_.assign(na, 1.0);
  for (const std::string& name : g.mirror_negate()) sign_[index(name)] = -1.0;
  for (const gaitopt::TrajectorySample& s : g.samples()) {
    if (s.q().size() < na || s.qd().size() < na)
      throw std::invalid_argument("a sample has fewer coordinates than actuated joints");
    t_.push_back(s.t());
    q_.emplace_back(s.q().begin(), s.q().begin() + na);
    qd_.emplace_back(s.qd().begin(), s.qd().begin() + na);
  }
}

void TrajectoryPlayer::at(double time, SetPoint& sp) const {
  sp.time = time;
  sp.step = static_cast<int>(std::floor(time / period_));
  const double tau = std::clamp(time - sp.step * period_, t_.front(), t_.back());
  const bool swapped = sp.step % 2 == 1;
  sp.stance = (stance_ == "left") != swapped ? "left" : "right";

  // The sample interval [t_i, t_i+1] holding tau; zero-length intervals (take-off, sampled
  // twice) are skipped, so the flight sample wins at take-off.
  std::size_t i = std::upper_bound(t_.begin(), t_.end(), tau) - t_.begin();
  i = std::clamp<std::size_t>(i, 1, t_.size() - 1) - 1;
  while (i + 1 < t_.size() - 1 && t_[i + 1] <= t_[i]) ++i;
  const double h = t_[i + 1] - t_[i];
  const double s = h > 0.0 ? (tau - t_[i]) / h : 0.0;
  // Cubic Hermite basis on [0, 1] and its derivative.
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1;
  const double d01 = -d00, d11 = 3 * s * s - 2 * s;
  const std::size_t na = joints_.size();
  sp.position.resize(na);
  sp.velocity.resize(na);
  for (std::size_t j = 0; j < na; ++j) {
    // Step k plays joint j as its mirror joint on odd steps, negated where the reflection
    // negates it.
    const std::size_t src = swapped ? static_cast<std::size_t>(mirror_[j]) : j;
    const double sign = swapped ? sign_[j] : 1.0;
    const double p0 = sign * q_[i][src], p1 = sign * q_[i + 1][src];
    const double v0 = sign * qd_[i][src], v1 = sign * qd_[i + 1][src];
    sp.position[j] = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1;
    sp.velocity[j] = h > 0.0 ? (d00 * p0 + d10 * h * v0 + d01 * p1 + d11 * h * v1) / h : v0;
  }
}

}  // namespace gaitopt::clients

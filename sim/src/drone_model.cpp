// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/drone_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tofpilot/sim/config_error.hpp"

namespace tofpilot::sim {
namespace {

constexpr double kGravityMps2 = 9.81;

double wrap_angle(double a) noexcept {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

// Loaded LiPo voltage against the charge left before the 3.2 V point (1 = full).
double loaded_voltage(double charge) noexcept {
  struct Knot {
    double charge, volts;
  };
  static constexpr Knot kCurve[] = {{0.0, 3.20},  {0.03, 3.32}, {0.10, 3.45}, {0.30, 3.60},
                                    {0.60, 3.75}, {0.90, 3.90}, {1.00, 4.05}};
  if (charge <= 0.0) return 3.20 + 2.0 * charge;  // steep knee past the warning point
  for (std::size_t i = 1; i < std::size(kCurve); ++i) {
    if (charge <= kCurve[i].charge) {
      const double f = (charge - kCurve[i - 1].charge) / (kCurve[i].charge - kCurve[i - 1].charge);
      return kCurve[i - 1].volts + f * (kCurve[i].volts - kCurve[i - 1].volts);
    }
  }
  return kCurve[std::size(kCurve) - 1].volts;
}

}  // namespace

std::string_view to_string(DronePhase phase) noexcept {
  switch (phase) {
    case DronePhase::kLanded: return "landed";
    case DronePhase::kTakingOff: return "taking_off";
    case DronePhase::kHovering: return "hovering";
    case DronePhase::kFlying: return "flying";
    case DronePhase::kLanding: return "landing";
    case DronePhase::kFalling: return "falling";
    case DronePhase::kCrashed: return "crashed";
  }
  return "?";
}

std::string_view to_string(LandingCause cause) noexcept {
  switch (cause) {
    case LandingCause::kNone: return "";
    case LandingCause::kLandCommand: return "land_command";
    case LandingCause::kWatchdog: return "watchdog";
    case LandingCause::kEmergencyStop: return "emergency_stop";
  }
  return "?";
}

DroneModel::DroneModel(const DroneParams& params, Vec2 spawn, double yaw_rad, double floor_z_m,
                       std::uint64_t seed, int index)
    : p_(params),
      rng_(Rng::stream(seed, 0xD0000 + static_cast<std::uint64_t>(index))),
      floor_z_m_(floor_z_m) {
  truth_.position = {spawn.x, spawn.y, floor_z_m};
  truth_.yaw_rad = yaw_rad;
  est_position_ = spawn;
  z_sp_ = floor_z_m;
}

double DroneModel::battery_v() const noexcept {
  const bool loaded = airborne() && phase_ != DronePhase::kFalling;
  return loaded_voltage(charge_) + (loaded ? 0.0 : 0.1);
}

void DroneModel::validate(const DroneParams& p) {
  auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw ConfigError(std::string("drone.") + field + ": must be positive");
    }
  };
  positive(p.body_radius_m, "body_radius_m");
  positive(p.body_half_height_m, "body_half_height_m");
  positive(p.velocity_tau_s, "velocity_tau_s");
  positive(p.max_accel_mps2, "max_accel_mps2");
  positive(p.attitude_natural_rad_s, "attitude_natural_rad_s");
  positive(p.attitude_damping, "attitude_damping");
  positive(p.vz_tau_s, "vz_tau_s");
  positive(p.flow_max_rad_s, "flow_max_rad_s");
  positive(p.flow_fusion_tau_s, "flow_fusion_tau_s");
  if (!(p.flow_lost_ratio > 1.0) || !std::isfinite(p.flow_lost_ratio)) {
    throw ConfigError("drone.flow_lost_ratio: must exceed 1 (the chip tracks up to its limit)");
  }
  if (!(p.thrust_to_weight > 1.0) || !std::isfinite(p.thrust_to_weight)) {
    throw ConfigError("drone.thrust_to_weight: must exceed 1 (the drone must lift itself)");
  }
  positive(p.yaw_rate_tau_s, "yaw_rate_tau_s");
  positive(p.height_tau_s, "height_tau_s");
  positive(p.max_vz_mps, "max_vz_mps");
  positive(p.takeoff_speed_mps, "takeoff_speed_mps");
  positive(p.landing_speed_mps, "landing_speed_mps");
  positive(p.hold_timeout_s, "hold_timeout_s");
  positive(p.estimate_error_tau_s, "estimate_error_tau_s");
  positive(p.estimate_error_tau_near_wall_s, "estimate_error_tau_near_wall_s");
  positive(p.drift_tau_s, "drift_tau_s");
  positive(p.hover_to_low_voltage_s, "hover_to_low_voltage_s");
  if (!(p.motors_off_timeout_s > p.hold_timeout_s)) {
    throw ConfigError("drone.motors_off_timeout_s: must exceed hold_timeout_s");
  }
  if (!(p.level_drag_per_s >= 0.0) || !(p.drift_sigma_mps >= 0.0) || !(p.brake_error_gain >= 0.0) ||
      !(p.flow_error_share >= 0.0) || !(p.velocity_noise_mps >= 0.0)) {
    throw ConfigError("drone: drag, drift, error gain and noise must not be negative");
  }
}

void DroneModel::apply(const idl::Command& command, double now_s) noexcept {
  // The emergency stop acts and latches whatever else holds the drone (a watchdog lock too).
  if (command.mode == idl::CommandMode::kEmergencyStop) {
    estop_latched_ = true;
    if (airborne() && phase_ != DronePhase::kFalling) {
      phase_ = DronePhase::kFalling;
      landing_cause_ = LandingCause::kEmergencyStop;
      fall_height_m_ = truth_.position.z - floor_z_m_;
    }
    return;
  }
  if (command.mode == idl::CommandMode::kResetEmergencyStop) {
    if (estop_latched_ && !airborne()) estop_latched_ = false;  // on the floor only
    return;
  }
  if (locked_ || estop_latched_) return;
  switch (command.mode) {
    case idl::CommandMode::kIdle: break;
    case idl::CommandMode::kTakeOff:
      if (phase_ == DronePhase::kLanded) {
        phase_ = DronePhase::kTakingOff;
        landing_cause_ = LandingCause::kNone;
        fall_height_m_ = 0.0;
        takeoff_target_z_ = floor_z_m_ + std::max(0.1, static_cast<double>(command.z_m));
        z_sp_ = truth_.position.z;
      }
      break;
    case idl::CommandMode::kVelocity:
      // Streamed setpoints outrank the high-level commander (take-off, hover, landing), as in
      // the firmware; a landed drone needs a take-off first (a simulator rule).
      if (phase_ == DronePhase::kTakingOff || phase_ == DronePhase::kHovering ||
          phase_ == DronePhase::kFlying || phase_ == DronePhase::kLanding) {
        phase_ = DronePhase::kFlying;
        vx_sp_ = static_cast<double>(command.vx_mps);
        vy_sp_ = static_cast<double>(command.vy_mps);
        yaw_rate_sp_ = deg_to_rad(static_cast<double>(command.yaw_rate_dps));
        z_sp_ = floor_z_m_ + static_cast<double>(command.z_m);
        last_setpoint_s_ = now_s;
      }
      break;
    case idl::CommandMode::kLand:
      if (phase_ == DronePhase::kTakingOff || phase_ == DronePhase::kHovering ||
          phase_ == DronePhase::kFlying) {
        phase_ = DronePhase::kLanding;
        landing_cause_ = LandingCause::kLandCommand;
        z_sp_ = truth_.position.z;
      }
      break;
    case idl::CommandMode::kEmergencyStop:
    case idl::CommandMode::kResetEmergencyStop: break;  // handled above
  }
}

void DroneModel::crash() noexcept {
  phase_ = DronePhase::kCrashed;
  truth_.velocity_mps = {};
  truth_.vz_mps = 0.0;
  truth_.yaw_rate_rad_s = 0.0;
  truth_.accel_mps2 = {};
  truth_.tilt_rad = {};
  truth_.tilt_rate_rad_s = {};
  truth_.pitch_rad = 0.0;
  truth_.roll_rad = 0.0;
}

void DroneModel::step(double dt_s, double now_s, bool near_wall) noexcept {
  const double speed = norm(truth_.velocity_mps);
  const bool motors_on = airborne() && phase_ != DronePhase::kFalling;
  charge_ -= (motors_on ? 1.0 + p_.speed_power_per_mps * speed : p_.idle_power) * dt_s /
             p_.hover_to_low_voltage_s;
  if (phase_ == DronePhase::kCrashed && truth_.position.z > floor_z_m_) {
    drop_wreck(dt_s);
    return;
  }
  if (!airborne()) return;
  if (phase_ == DronePhase::kFalling) {
    free_fall(dt_s);
    return;
  }
  Demand demand;
  if (!advance_phase(dt_s, now_s, &demand)) return;
  fly(dt_s, demand, near_wall);
}

void DroneModel::drop_wreck(double dt_s) noexcept {
  // The wreck drops straight down, so it does not hang in the air for others to hit.
  truth_.vz_mps -= kGravityMps2 * dt_s;
  truth_.position.z = std::max(floor_z_m_, truth_.position.z + truth_.vz_mps * dt_s);
  if (truth_.position.z <= floor_z_m_) truth_.vz_mps = 0.0;
}

void DroneModel::free_fall(double dt_s) noexcept {
  truth_.vz_mps -= kGravityMps2 * dt_s;
  truth_.velocity_mps = truth_.velocity_mps * std::exp(-dt_s / 0.5);
  truth_.position.x += truth_.velocity_mps.x * dt_s;
  truth_.position.y += truth_.velocity_mps.y * dt_s;
  truth_.position.z += truth_.vz_mps * dt_s;
  est_position_ = est_position_ + truth_.velocity_mps * dt_s;
  if (truth_.position.z <= floor_z_m_) {
    truth_.position.z = floor_z_m_;
    truth_.velocity_mps = {};
    truth_.vz_mps = 0.0;
    truth_.yaw_rate_rad_s = 0.0;
    phase_ = DronePhase::kLanded;
  }
}

bool DroneModel::advance_phase(double dt_s, double now_s, Demand* demand) noexcept {
  switch (phase_) {
    case DronePhase::kTakingOff:
      z_sp_ = std::min(takeoff_target_z_, z_sp_ + p_.takeoff_speed_mps * dt_s);
      if (z_sp_ >= takeoff_target_z_ && std::abs(truth_.position.z - takeoff_target_z_) < 0.03) {
        phase_ = DronePhase::kHovering;
      }
      break;
    case DronePhase::kHovering: break;
    case DronePhase::kFlying: {
      const double silent_s = now_s - last_setpoint_s_;
      if (silent_s > p_.motors_off_timeout_s) {
        // Firmware: free fall, motors stop, locked until a reboot.
        phase_ = DronePhase::kFalling;
        landing_cause_ = LandingCause::kWatchdog;
        fall_height_m_ = truth_.position.z - floor_z_m_;
        locked_ = true;
        return false;
      }
      if (silent_s <= p_.hold_timeout_s) {
        demand->velocity_mps = rotate({vx_sp_, vy_sp_}, truth_.yaw_rad);
        demand->yaw_rate_rad_s = yaw_rate_sp_;
      } else {
        demand->level_out = true;
      }
      break;
    }
    case DronePhase::kLanding:
      z_sp_ -= p_.landing_speed_mps * dt_s;
      if (truth_.position.z < floor_z_m_ + p_.landing_cutoff_m) {
        phase_ = DronePhase::kFalling;  // motors off for the last centimetres
        fall_height_m_ = truth_.position.z - floor_z_m_;
        return false;
      }
      break;
    default: break;
  }
  return true;
}

void DroneModel::fly(double dt_s, const Demand& demand, bool near_wall) noexcept {
  // Ornstein-Uhlenbeck drift of the estimate, exact discretisation.
  if (p_.drift_sigma_mps > 0.0) {
    const double keep = std::exp(-dt_s / p_.drift_tau_s);
    const double kick = p_.drift_sigma_mps * std::sqrt(1.0 - keep * keep);
    drift_mps_ = drift_mps_ * keep + Vec2{kick * rng_.normal(), kick * rng_.normal()};
  }
  // The velocity controller tracks the estimate, so an estimate error becomes real drift.
  const Vec2 v_est = estimated_velocity();
  Vec2 accel_cmd = (demand.velocity_mps - v_est) * (1.0 / p_.velocity_tau_s);
  const double a_norm = norm(accel_cmd);
  if (a_norm > p_.max_accel_mps2) accel_cmd = accel_cmd * (p_.max_accel_mps2 / a_norm);
  // Levelled out, the drone coasts: only rotor drag slows it (it does not brake).
  if (demand.level_out) accel_cmd = truth_.velocity_mps * (-p_.level_drag_per_s);
  const Vec2 accel = tilt_toward(accel_cmd, dt_s);
  truth_.velocity_mps = truth_.velocity_mps + accel * dt_s;
  truth_.accel_mps2 = accel;
  update_estimate_error(accel, dt_s, near_wall);

  truth_.position.x += truth_.velocity_mps.x * dt_s;
  truth_.position.y += truth_.velocity_mps.y * dt_s;
  est_position_ = est_position_ + estimated_velocity() * dt_s;

  truth_.yaw_rate_rad_s +=
      (demand.yaw_rate_rad_s - truth_.yaw_rate_rad_s) * (1.0 - std::exp(-dt_s / p_.yaw_rate_tau_s));
  truth_.yaw_rad = wrap_angle(truth_.yaw_rad + truth_.yaw_rate_rad_s * dt_s);
  track_height(dt_s);

  // Nose down to speed up forward, right side down to accelerate right.
  const Vec2 tilt_body = rotate(truth_.tilt_rad, -truth_.yaw_rad);
  truth_.pitch_rad = tilt_body.x;
  truth_.roll_rad = -tilt_body.y;
}

Vec2 DroneModel::tilt_toward(Vec2 accel_cmd, double dt_s) noexcept {
  const Vec2 tilt_cmd{std::atan2(accel_cmd.x, kGravityMps2), std::atan2(accel_cmd.y, kGravityMps2)};
  // Semi-implicit Euler: stable at the 300 Hz tick for these frequencies.
  const double w = p_.attitude_natural_rad_s;
  const Vec2 angular_accel = (tilt_cmd - truth_.tilt_rad) * (w * w) -
                             truth_.tilt_rate_rad_s * (2.0 * p_.attitude_damping * w);
  truth_.tilt_rate_rad_s = truth_.tilt_rate_rad_s + angular_accel * dt_s;
  truth_.tilt_rad = truth_.tilt_rad + truth_.tilt_rate_rad_s * dt_s;
  // Thrust along the body axis: what the height needs, over cos(tilt), up to the most the
  // battery gives. The horizontal part accelerates, the vertical part holds the height.
  const double tilt = std::min(norm(truth_.tilt_rad), 1.2);
  const double volts = loaded_voltage(charge_) / 4.05;
  const double thrust_max = kGravityMps2 * p_.thrust_to_weight * volts * volts;
  const double vz_want =
      std::clamp((z_sp_ - truth_.position.z) / p_.height_tau_s, -p_.max_vz_mps, p_.max_vz_mps);
  const double az_want = (vz_want - truth_.vz_mps) / p_.vz_tau_s;
  const double thrust = std::clamp((kGravityMps2 + az_want) / std::cos(tilt), 0.0, thrust_max);
  vertical_accel_mps2_ = thrust * std::cos(tilt) - kGravityMps2;
  const double horizontal = thrust * std::sin(tilt);
  if (tilt < 1e-9) return {};
  return truth_.tilt_rad * (horizontal / norm(truth_.tilt_rad));
}

void DroneModel::track_height(double dt_s) noexcept {
  truth_.vz_mps += vertical_accel_mps2_ * dt_s;
  truth_.position.z += truth_.vz_mps * dt_s;
  if (truth_.position.z < floor_z_m_) {  // sunk to the floor (it can hover down to 3.2 V)
    truth_.position.z = floor_z_m_;
    truth_.vz_mps = 0.0;
  }
}

void DroneModel::update_estimate_error(Vec2 accel, double dt_s, bool near_wall) noexcept {
  const double v_norm = norm(truth_.velocity_mps);
  if (v_norm > 0.05) {
    const Vec2 along = truth_.velocity_mps * (1.0 / v_norm);
    const double decel = -dot(accel, along);
    if (decel > p_.brake_decel_threshold_mps2) {
      estimate_error_ = estimate_error_ + along * (p_.brake_error_gain * decel * dt_s);
    }
  }
  // Flow: ground motion over the height, plus the rotation (a tilt toward -x while moving
  // +x sweeps the view the same way the ground moves).
  const double height_m = std::max(0.05, truth_.position.z - floor_z_m_);
  const Vec2 flow = truth_.velocity_mps * (1.0 / height_m) - truth_.tilt_rate_rad_s;
  truth_.flow_rad_s = norm(flow);
  truth_.flow_saturated = truth_.flow_rad_s > p_.flow_max_rad_s;
  if (truth_.flow_saturated) {
    // Past its limit the chip tracks worse and worse, and not at all at flow_lost_ratio
    // times it: what it reports falls to zero, and what it misses, the estimator misses.
    const double over = (truth_.flow_rad_s / p_.flow_max_rad_s - 1.0) / (p_.flow_lost_ratio - 1.0);
    const double reported_rad_s = p_.flow_max_rad_s * std::max(0.0, 1.0 - over);
    const double missed_share = (truth_.flow_rad_s - reported_rad_s) / truth_.flow_rad_s;
    const Vec2 missed_mps = flow * (missed_share * height_m * p_.flow_error_share);
    estimate_error_ = estimate_error_ + missed_mps * (dt_s / p_.flow_fusion_tau_s);
  }
  const double tau_e = near_wall ? p_.estimate_error_tau_near_wall_s : p_.estimate_error_tau_s;
  estimate_error_ = estimate_error_ * std::exp(-dt_s / tau_e);
}

namespace {

idl::FlightMode flight_mode_of(DronePhase phase) noexcept {
  using idl::FlightMode;
  switch (phase) {
    case DronePhase::kLanded: return FlightMode::kLanded;
    case DronePhase::kTakingOff: return FlightMode::kTakingOff;
    case DronePhase::kHovering:
    case DronePhase::kFlying: return FlightMode::kFlying;
    case DronePhase::kLanding:
    case DronePhase::kFalling: return FlightMode::kLanding;
    case DronePhase::kCrashed: return FlightMode::kCrashed;
  }
  return FlightMode::kFlying;
}

}  // namespace

void DroneModel::fill_common(idl::DroneState* out, Vec2 position, Vec2 velocity) const noexcept {
  out->flight_mode = estop_latched_ && phase_ != DronePhase::kCrashed ? idl::FlightMode::kStopped
                                                                      : flight_mode_of(phase_);
  const double volts = battery_v();
  out->battery_state =
      volts < p_.low_voltage_v ? idl::BatteryState::kLowPower : idl::BatteryState::kOnBattery;
  const Vec2 v_body = rotate(velocity, -truth_.yaw_rad);
  out->position_m = {static_cast<float>(position.x), static_cast<float>(position.y),
                     static_cast<float>(truth_.position.z - floor_z_m_)};
  out->velocity_mps = {static_cast<float>(velocity.x), static_cast<float>(velocity.y),
                       static_cast<float>(truth_.vz_mps)};
  out->body_velocity_mps = {static_cast<float>(v_body.x), static_cast<float>(v_body.y),
                            static_cast<float>(truth_.vz_mps)};
  out->roll_deg = static_cast<float>(rad_to_deg(truth_.roll_rad));
  out->pitch_deg = static_cast<float>(rad_to_deg(truth_.pitch_rad));
  out->yaw_deg = static_cast<float>(rad_to_deg(truth_.yaw_rad));
  out->battery_v = static_cast<float>(volts);
}

void DroneModel::fill_truth(idl::DroneState* out) const noexcept {
  fill_common(out, {truth_.position.x, truth_.position.y}, truth_.velocity_mps);
  out->position_frame = idl::PositionFrame::kWorld;
}

void DroneModel::fill_state(idl::DroneState* out) noexcept {
  // The draws in this order (velocity noise, then position noise), as they always were.
  const Vec2 v_est = estimated_velocity() + Vec2{p_.velocity_noise_mps * rng_.normal(),
                                                 p_.velocity_noise_mps * rng_.normal()};
  Vec2 reported = est_position_;
  if (p_.absolute_positioning) {
    reported = Vec2{truth_.position.x + p_.absolute_position_sigma_m * rng_.normal(),
                    truth_.position.y + p_.absolute_position_sigma_m * rng_.normal()};
  }
  fill_common(out, reported, v_est);
  // Flow deck: dead reckoning from the spawn, drifting its own way for every drone.
  out->position_frame =
      p_.absolute_positioning ? idl::PositionFrame::kWorld : idl::PositionFrame::kOdometry;
}

}  // namespace tofpilot::sim

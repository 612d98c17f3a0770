// SPDX-License-Identifier: Apache-2.0
// Kinematic Crazyflie-class drone: velocity/yaw-rate/height tracking with first-order responses
// and acceleration limits, attitude from acceleration, the commander watchdog, take-off and
// landing, a battery, and a state estimate that differs from ground truth.
#pragma once

#include <cstdint>
#include <string_view>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/rng.hpp"
#include "tofpilot/sim/scene.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {

/// Physical and firmware constants of the model. Defaults: Crazyflie 2.1 with the paper's
/// 35 g set-up (docs/simulator.md gives the source of each).
struct DroneParams {
  /// An absolute positioning system (Lighthouse, UWB, motion capture) in the room: the reported
  /// position is the true one plus absolute_position_sigma_m of noise. false: flow deck only,
  /// the reported position drifts with the velocity estimate (the paper's set-up). Swarms
  /// need it: drones can only keep apart if their positions share one frame.
  bool absolute_positioning = false;
  double absolute_position_sigma_m = 0.01;
  double body_radius_m = 0.065;  ///< propeller tips: 92 mm motor diagonal + props
  double body_half_height_m = 0.03;
  double velocity_tau_s = 0.2;  ///< horizontal velocity response
  /// Tilt the velocity controller may command: the firmware's 20 deg roll/pitch limit
  /// (tan 20 deg x g). The attitude loop overshoots it briefly.
  double max_accel_mps2 = 3.6;
  // Attitude loop: second order toward the commanded tilt. Underdamped like the Crazyflie's
  // attitude PID: a sudden brake overshoots the tilt limit and pitches fast, which is what
  // the flow sensor below cannot follow.
  double attitude_natural_rad_s = 18.0;
  double attitude_damping = 0.6;
  /// Most thrust over the weight with a full battery (4.05 V loaded): about 60 g of thrust
  /// for the 35 g set-up. It falls with the square of the battery voltage (1.06 at the 3.2 V
  /// landing point). Tilted, only cos(tilt) of it holds the height: a hard brake late in a
  /// flight loses height.
  double thrust_to_weight = 1.7;
  double vz_tau_s = 0.05;  ///< the thrust loop's vertical-speed response
  // Flow deck: the optical-flow chip loses track beyond its rate limit; the apparent ground
  // motion is the translation over the height plus the body's rotation, which add up while
  // braking (nose up while flying forward). What it misses, the estimate misses.
  double flow_max_rad_s = 7.4;  ///< PMW3901 limit
  /// Beyond the limit the chip's frame-to-frame match degrades; at this multiple of the
  /// limit it reports no motion at all (the estimate then decays toward standing still).
  double flow_lost_ratio = 1.5;
  double flow_fusion_tau_s = 0.1;  ///< how fast the estimator follows the flow it is given
  /// Share of the missed flow that reaches the estimate (less with absolute positions fused).
  double flow_error_share = 1.0;
  double yaw_rate_tau_s = 0.08;
  double height_tau_s = 0.3;
  double max_vz_mps = 1.0;
  double takeoff_speed_mps = 0.33;    ///< firmware app: 1 cm per 30 ms
  double landing_speed_mps = 0.25;    ///< firmware app: 1 cm per 40 ms
  double landing_cutoff_m = 0.08;     ///< motors off below this height
  double hold_timeout_s = 0.5;        ///< commander watchdog: level out (coast), hold height
  double level_drag_per_s = 0.35;     ///< level and coasting: rotor drag slows it (tau ~3 s)
  double motors_off_timeout_s = 2.0;  ///< commander watchdog: motors off
  // State estimate (Flow deck + EKF): after hard braking the velocity estimate lags the truth,
  // so the drone drifts on while it believes it has stopped (paper: ~0.13 m/s after braking
  // from 3 m/s, decaying within ~4 s, longer next to walls).
  double brake_decel_threshold_mps2 = 2.0;
  double brake_error_gain = 0.066;  ///< per m/s of hard braking: from 3 m/s, ~0.13 m/s
  double estimate_error_tau_s = 1.3;
  double estimate_error_tau_near_wall_s = 3.5;
  double near_wall_m = 0.5;
  double velocity_noise_mps = 0.01;  ///< white noise on the reported velocity
  /// Slowly wandering velocity-estimate bias (optical flow over texture, air currents): the
  /// hover drift of a real Crazyflie. Ornstein-Uhlenbeck, per axis.
  double drift_sigma_mps = 0.04;
  double drift_tau_s = 1.5;
  // Battery: hover reaches the low-voltage warning (3.2 V held 5 s) after 7'22" (paper).
  double hover_to_low_voltage_s = 437.0;
  double speed_power_per_mps = 0.2;  ///< extra drain per m/s of speed (maze: ~6.5 min)
  double idle_power = 0.02;          ///< on the ground, motors off
  double low_voltage_v = 3.2;
};

/// What the drone is doing.
enum class DronePhase : std::uint8_t {
  kLanded,     ///< on the floor, motors off
  kTakingOff,  ///< climbing to the take-off height
  kHovering,   ///< airborne, holding position, not streamed (no watchdog)
  kFlying,     ///< following streamed setpoints (watchdog armed)
  kLanding,    ///< descending to the floor
  kFalling,    ///< motors off in the air (watchdog or emergency stop)
  kCrashed,
};
[[nodiscard]] std::string_view to_string(DronePhase phase) noexcept;

/// Why the drone ended on the floor.
enum class LandingCause : std::uint8_t {
  kNone,
  kLandCommand,  ///< a land command (reason read from the battery at that time)
  kWatchdog,     ///< no setpoint for motors_off_timeout_s
  kEmergencyStop,
};
/// "", "land_command", "watchdog", "emergency_stop".
[[nodiscard]] std::string_view to_string(LandingCause cause) noexcept;

struct DroneTruth {
  Vec3 position{};
  Vec2 velocity_mps{};  ///< world frame
  double vz_mps = 0.0;
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double pitch_rad = 0.0;  ///< nose down positive
  double roll_rad = 0.0;   ///< right side down positive
  Vec2 accel_mps2{};       ///< world frame, last step
  /// Tilt as the angles that accelerate the body along world x and y, and their rates.
  Vec2 tilt_rad{};
  Vec2 tilt_rate_rad_s{};
  /// Apparent ground motion seen by the flow sensor, and whether it exceeded the sensor.
  double flow_rad_s = 0.0;
  bool flow_saturated = false;
};

class DroneModel {
 public:
  DroneModel(const DroneParams& params, Vec2 spawn, double yaw_rad, double floor_z_m,
             std::uint64_t seed, int index);

  /// Applies one command at simulation time now_s (setpoints feed the watchdog).
  void apply(const idl::Command& command, double now_s) noexcept;
  /// Advances by dt_s. `near_wall` slows the estimate-error decay (wall effect).
  void step(double dt_s, double now_s, bool near_wall) noexcept;
  /// After a collision: the drone stops and its wreck drops to the floor.
  void crash() noexcept;

  [[nodiscard]] const DroneTruth& truth() const noexcept { return truth_; }
  [[nodiscard]] DronePhase phase() const noexcept { return phase_; }
  [[nodiscard]] bool airborne() const noexcept {
    return phase_ != DronePhase::kLanded && phase_ != DronePhase::kCrashed;
  }
  [[nodiscard]] LandingCause landing_cause() const noexcept { return landing_cause_; }
  /// Height above the floor at which the motors last stopped in the air (a fall), else 0.
  [[nodiscard]] double fall_height_m() const noexcept { return fall_height_m_; }
  /// After the watchdog cut the motors the firmware stays locked until a reboot: every
  /// command is ignored.
  [[nodiscard]] bool locked() const noexcept { return locked_; }
  /// An emergency stop latched: take-off, setpoints and land are ignored, and the state says
  /// FlightMode::kStopped, until a kResetEmergencyStop on the floor.
  [[nodiscard]] bool estop_latched() const noexcept { return estop_latched_; }
  [[nodiscard]] double battery_v() const noexcept;
  [[nodiscard]] double state_of_charge() const noexcept { return charge_; }
  /// Set the remaining charge (0..1): tests and scenarios that start with a used battery.
  void set_state_of_charge(double charge) noexcept { charge_ = charge; }
  [[nodiscard]] Vec2 estimated_position() const noexcept { return est_position_; }
  [[nodiscard]] Vec2 estimated_velocity() const noexcept {
    return truth_.velocity_mps - estimate_error_ - drift_mps_;
  }
  [[nodiscard]] Vec2 estimate_error() const noexcept { return estimate_error_; }
  /// Fills the drone's own report (estimate, not truth); seq and stamp are the caller's.
  void fill_state(idl::DroneState* out) noexcept;
  /// Fills the true pose, velocity and attitude (the simulator's ground-truth topic) in the
  /// same message type; draws no random numbers, so publishing it leaves a run unchanged.
  void fill_truth(idl::DroneState* out) const noexcept;
  /// Throws ConfigError naming the field for an impossible parameter set.
  static void validate(const DroneParams& params);
  /// The hover setpoint being tracked, in world terms (for tests).
  [[nodiscard]] double setpoint_z_m() const noexcept { return z_sp_; }

 private:
  /// What the flight controller is asked to do this tick.
  struct Demand {
    Vec2 velocity_mps{};  ///< world frame
    double yaw_rate_rad_s = 0.0;
    bool level_out = false;  ///< roll/pitch 0, yaw rate 0, x/y not controlled, height held
  };
  /// Everything of a DroneState but seq and stamp, from the given position and velocity.
  void fill_common(idl::DroneState* out, Vec2 position, Vec2 velocity) const noexcept;
  // The steps of step().
  void drop_wreck(double dt_s) noexcept;
  void free_fall(double dt_s) noexcept;
  /// Advances take-off, the watchdogs and landing; false when the motors just stopped.
  bool advance_phase(double dt_s, double now_s, Demand* demand) noexcept;
  void fly(double dt_s, const Demand& demand, bool near_wall) noexcept;
  /// The attitude loop toward the tilt that gives accel_cmd; returns the horizontal
  /// acceleration, and sets the vertical one the remaining thrust allows.
  Vec2 tilt_toward(Vec2 accel_cmd, double dt_s) noexcept;
  void track_height(double dt_s) noexcept;
  /// Estimate errors: the lag after hard braking and what a saturated flow sensor misses.
  void update_estimate_error(Vec2 accel, double dt_s, bool near_wall) noexcept;
  DroneParams p_;
  Rng rng_;
  double floor_z_m_;
  DronePhase phase_ = DronePhase::kLanded;
  LandingCause landing_cause_ = LandingCause::kNone;
  DroneTruth truth_{};
  // Setpoint being tracked (body-frame velocity, yaw rate, absolute height).
  double vx_sp_ = 0.0, vy_sp_ = 0.0, yaw_rate_sp_ = 0.0, z_sp_ = 0.0;
  double takeoff_target_z_ = 0.0;
  double last_setpoint_s_ = 0.0;
  Vec2 estimate_error_{};
  Vec2 drift_mps_{};
  double vertical_accel_mps2_ = 0.0;  // set by tilt_toward, integrated by track_height
  Vec2 est_position_{};
  double charge_ = 1.0;  // 1 full .. 0 at the low-voltage point under hover load
  double fall_height_m_ = 0.0;
  bool locked_ = false;
  bool estop_latched_ = false;
};

}  // namespace tofpilot::sim

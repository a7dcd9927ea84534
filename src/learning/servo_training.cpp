#include "visnav/learning/servo_training.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "visnav/core/stage_clock.hpp"

namespace visnav::learning {

nlohmann::json ServoTraining::to_json() const {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& p : result.curve)
    curve.push_back(
        {{"epoch", p.epoch}, {"train_mse", p.train_mse}, {"validation_mse", p.validation_mse}});
  return {
      {"samples", samples},
      {"rejected_postures", rejected},
      {"train_samples", result.train_samples},
      {"validation_samples", result.validation_samples},
      {"best_epoch", result.best_epoch},
      {"train_mse", result.train_mse},
      {"validation_mse", result.validation_mse},
      {"validation_rms",
       {{"dx_m", result.validation_rms.at(0)},
        {"dy_m", result.validation_rms.at(1)},
        {"dtheta_rad", result.validation_rms.at(2)}}},
      {"command_rms",
       {{"v_mps", command_rms_v}, {"omega_radps", command_rms_omega}, {"wheel_radps", wheel_rms}}},
      {"data_seconds", data_seconds},
      {"train_seconds", result.seconds},
      {"curve", curve}};
}

namespace {

using DataFn = ServoData (*)(const ServoGeometry&, const ServoDataOptions&, const DataProgress&);
using CommandFn = std::function<geometry::Twist2(const Eigen::RowVectorXd&)>;

/// Data, training, and the command comparison on fresh samples from the same ranges (the
/// validation split's rows are the Mlp's seeded shuffle, so fresh samples stand in for them:
/// same distribution).
ServoTraining train_and_compare(const ServoGeometry& g, const ServoTrainingOptions& o,
                                DataFn generate, const CommandFn& command) {
  ServoTraining t;
  const auto t0 = SteadyClock::now();
  const ServoData data = generate(g, o.data, o.data_progress);
  t.data_seconds = ms_since(t0) / 1000.0;
  t.samples = static_cast<int>(data.X.rows());
  t.rejected = data.rejected;
  t.result = t.mlp.train(data.X, data.Y, o.mlp, o.train_progress);

  ServoDataOptions vo = o.data;
  vo.samples = std::max(10, t.result.validation_samples);
  vo.seed = o.data.seed + 7919;
  const ServoData val = generate(g, vo, {});
  const Eigen::MatrixXd pred = t.mlp.predict_rows(val.X);
  double sv = 0, sw = 0, swheel = 0;
  for (Eigen::Index i = 0; i < val.X.rows(); ++i) {
    const geometry::Twist2 a = command(pred.row(i)), b = command(val.Y.row(i));
    const robot::WheelSpeeds wa = robot::to_wheel_speeds(a, o.drive),
                             wb = robot::to_wheel_speeds(b, o.drive);
    t.wheels_learned.push_back(wa);
    t.wheels_true.push_back(wb);
    sv += (a.v - b.v) * (a.v - b.v);
    sw += (a.omega - b.omega) * (a.omega - b.omega);
    swheel += 0.5 * ((wa.left - wb.left) * (wa.left - wb.left) +
                     (wa.right - wb.right) * (wa.right - wb.right));
  }
  const double n = static_cast<double>(val.X.rows());
  t.command_rms_v = std::sqrt(sv / n);
  t.command_rms_omega = std::sqrt(sw / n);
  t.wheel_rms = std::sqrt(swheel / n);
  return t;
}

}  // namespace

ServoTraining train_servo_model(const ServoGeometry& g, const ServoTrainingOptions& o) {
  return train_and_compare(g, o, generate_servo_data, [&](const Eigen::RowVectorXd& y) {
    return control::posture_law({y[0], y[1], y[2]}, o.gains);
  });
}

ServoTraining train_feature_change_model(const ServoGeometry& g, const ServoTrainingOptions& o,
                                         const control::FeatureChangeGains& gains) {
  return train_and_compare(g, o, generate_feature_change_data, [&](const Eigen::RowVectorXd& y) {
    return control::feature_change_command({y[0], y[1], y[2]}, gains);
  });
}

}  // namespace visnav::learning

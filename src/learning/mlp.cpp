#include "visnav/learning/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/ml.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/core/stage_clock.hpp"

namespace visnav::learning {

namespace {

constexpr double kOutputRange = 0.95;  // targets scaled into +-0.95 (see mlp.hpp)
constexpr const char* kFormat = "visnav-mlp-1";

cv::Mat to_float_mat(const Eigen::MatrixXd& m) {
  cv::Mat out;
  const Eigen::MatrixXf f = m.cast<float>();
  cv::eigen2cv(f, out);
  return out;
}

double mse(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.size() == 0 ? 0.0 : (a - b).squaredNorm() / static_cast<double>(a.size());
}

Eigen::MatrixXd rows_of(const Eigen::MatrixXd& m, const std::vector<int>& idx) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(idx.size()), m.cols());
  for (std::size_t i = 0; i < idx.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = m.row(idx[i]);
  return out;
}

std::string to_string_model(const cv::Ptr<cv::ml::ANN_MLP>& model) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "model"
     << "{";
  model->write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

cv::Ptr<cv::ml::ANN_MLP> from_string_model(const std::string& text) {
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  auto model = cv::ml::ANN_MLP::create();
  model->read(fs["model"]);
  return model;
}

Eigen::VectorXd read_vector(const cv::FileNode& root, const char* key, int size,
                            const std::string& path) {
  const cv::FileNode n = root[key];
  require(!n.empty(), "model '{}': no '{}'", path, key);
  cv::Mat m;
  n >> m;
  require(m.total() == static_cast<std::size_t>(size) && m.channels() == 1,
          "model '{}': '{}' has {} values, expected {}", path, key, m.total(), size);
  m.convertTo(m, CV_64F);
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = m.at<double>(i);
  require(v.allFinite(), "model '{}': '{}' is not finite", path, key);
  return v;
}

}  // namespace

std::string_view to_string(TrainMethod m) {
  return m == TrainMethod::kRprop ? "rprop" : "backprop";
}

TrainMethod parse_train_method(const std::string& name) {
  if (name == "rprop") return TrainMethod::kRprop;
  if (name == "backprop") return TrainMethod::kBackprop;
  fail("training method '{}' is not one of: backprop, rprop", name);
}

void MlpOptions::validate() const {
  require(hidden[0] >= 1 && hidden[1] >= 1 && hidden[0] <= 4096 && hidden[1] <= 4096,
          "mlp: hidden layer sizes must be in [1, 4096], got {},{}", hidden[0], hidden[1]);
  require(std::isfinite(learning_rate) && learning_rate > 0 && learning_rate <= 10,
          "mlp: learning_rate must be in (0, 10], got {}", learning_rate);
  require(std::isfinite(momentum) && momentum >= 0 && momentum < 1,
          "mlp: momentum must be in [0, 1), got {}", momentum);
  require(max_epochs >= 1 && max_epochs <= 1000000, "mlp: max_epochs must be in [1, 1e6], got {}",
          max_epochs);
  require(epochs_per_check >= 1, "mlp: epochs_per_check must be >= 1, got {}", epochs_per_check);
  require(std::isfinite(rprop_dw0) && rprop_dw0 > 0 && rprop_dw0 <= 10,
          "mlp: rprop_dw0 must be in (0, 10], got {}", rprop_dw0);
  require(patience_checks >= 1, "mlp: patience_checks must be >= 1, got {}", patience_checks);
  require(std::isfinite(validation_fraction) && validation_fraction > 0 && validation_fraction < 1,
          "mlp: validation_fraction must be in (0, 1), got {}", validation_fraction);
}

struct Mlp::Impl {
  cv::Ptr<cv::ml::ANN_MLP> model;
};

Mlp::Mlp() : impl_(std::make_unique<Impl>()) {}
Mlp::~Mlp() = default;
Mlp::Mlp(Mlp&&) noexcept = default;
Mlp& Mlp::operator=(Mlp&&) noexcept = default;
Mlp::Mlp(const Mlp& o)
    : impl_(std::make_unique<Impl>()),
      inputs_(o.inputs_),
      outputs_(o.outputs_),
      layers_(o.layers_),
      in_mean_(o.in_mean_),
      in_std_(o.in_std_),
      out_mid_(o.out_mid_),
      out_half_(o.out_half_) {
  // ANN_MLP has no clone: a deep copy goes through its serialisation.
  if (o.impl_->model) impl_->model = from_string_model(to_string_model(o.impl_->model));
}
Mlp& Mlp::operator=(const Mlp& o) {
  if (this != &o) *this = Mlp(o);
  return *this;
}

Eigen::MatrixXd Mlp::scale_in(const Eigen::MatrixXd& X) const {
  return (X.rowwise() - in_mean_.transpose()).array().rowwise() / in_std_.transpose().array();
}

Eigen::MatrixXd Mlp::unscale_out(const Eigen::MatrixXd& Ys) const {
  return ((Ys / kOutputRange).array().rowwise() * out_half_.transpose().array()).rowwise() +
         out_mid_.transpose().array();
}

Eigen::MatrixXd Mlp::raw_predict(const Eigen::MatrixXd& Xs) const {
  cv::Mat out;
  // For regression the outputs are the matrix, not the return value (an argmax for one row).
  impl_->model->predict(to_float_mat(Xs), out);
  Eigen::MatrixXf f;
  cv::cv2eigen(out, f);
  return f.cast<double>();
}

Eigen::MatrixXd Mlp::scale_out(const Eigen::MatrixXd& Y) const {
  return ((Y.rowwise() - out_mid_.transpose()).array().rowwise() / out_half_.transpose().array()) *
         kOutputRange;
}

void Mlp::fit_scaling(const Eigen::MatrixXd& Xt, const Eigen::MatrixXd& Yt) {
  in_mean_ = Xt.colwise().mean().transpose();
  in_std_ = ((Xt.rowwise() - in_mean_.transpose()).array().square().colwise().sum() /
             static_cast<double>(Xt.rows()))
                .sqrt()
                .transpose();
  for (Eigen::Index i = 0; i < in_std_.size(); ++i)
    if (!(in_std_[i] > 1e-12)) in_std_[i] = 1.0;  // a constant input stays at 0
  const Eigen::VectorXd lo = Yt.colwise().minCoeff().transpose();
  const Eigen::VectorXd hi = Yt.colwise().maxCoeff().transpose();
  out_mid_ = (lo + hi) / 2;
  out_half_ = (hi - lo) / 2;
  for (Eigen::Index i = 0; i < out_half_.size(); ++i)
    if (!(out_half_[i] > 1e-12)) out_half_[i] = 1.0;
}

namespace {

// Training (t) and validation (v) inputs and labels.
struct Split {
  Eigen::MatrixXd Xt, Yt, Xv, Yv;
};

// Validation split: a seeded shuffle, the first fraction held out.
Split validation_split(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                       const MlpOptions& options) {
  std::vector<int> idx(static_cast<std::size_t>(X.rows()));
  std::iota(idx.begin(), idx.end(), 0);
  Rng rng(options.seed);
  for (std::size_t i = idx.size() - 1; i > 0; --i) std::swap(idx[i], idx[rng.index(i + 1)]);
  const int n_val = std::max(1, static_cast<int>(std::lround(options.validation_fraction *
                                                             static_cast<double>(X.rows()))));
  require(n_val < X.rows(), "mlp: the validation split leaves no training samples");
  const std::vector<int> val_idx(idx.begin(), idx.begin() + n_val);
  const std::vector<int> train_idx(idx.begin() + n_val, idx.end());
  return {rows_of(X, train_idx), rows_of(Y, train_idx), rows_of(X, val_idx), rows_of(Y, val_idx)};
}

// `check` epochs per train() call.
cv::Ptr<cv::ml::ANN_MLP> make_model(const std::vector<int>& layers, const MlpOptions& options,
                                    int check) {
  auto model = cv::ml::ANN_MLP::create();
  model->setLayerSizes(cv::Mat(layers).reshape(1, 1));
  model->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 0, 0);
  if (options.method == TrainMethod::kRprop)
    model->setTrainMethod(cv::ml::ANN_MLP::RPROP, options.rprop_dw0, FLT_EPSILON);
  else
    model->setTrainMethod(cv::ml::ANN_MLP::BACKPROP, options.learning_rate, options.momentum);
  model->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, check, 0.0));
  return model;
}

// Trains `check` epochs at a time (on the scaled split s) until the validation error has not
// improved for options.patience_checks checks; the curve, the best epoch and its errors go to
// `result`. Returns the best model, serialised.
std::string train_until_stalled(
    const cv::Ptr<cv::ml::ANN_MLP>& model, const cv::Ptr<cv::ml::TrainData>& data, int check,
    const Split& s, const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& raw_predict,
    const MlpOptions& options, const TrainProgress& progress, TrainResult& result) {
  double best = std::numeric_limits<double>::infinity();
  std::string best_model;
  int since_best = 0;
  for (int epoch = check; epoch <= options.max_epochs; epoch += check) {
    const int flags = cv::ml::ANN_MLP::NO_INPUT_SCALE | cv::ml::ANN_MLP::NO_OUTPUT_SCALE |
                      (epoch == check ? 0 : cv::ml::ANN_MLP::UPDATE_WEIGHTS);
    model->train(data, flags);
    CurvePoint p;
    p.epoch = epoch;
    p.train_mse = mse(raw_predict(s.Xt), s.Yt);
    p.validation_mse = mse(raw_predict(s.Xv), s.Yv);
    require(std::isfinite(p.train_mse), "mlp: training diverged at epoch {}", epoch);
    result.curve.push_back(p);
    if (progress) progress(epoch, options.max_epochs, p.train_mse, p.validation_mse);
    if (p.validation_mse < best) {
      best = p.validation_mse;
      best_model = to_string_model(model);
      result.best_epoch = epoch;
      result.train_mse = p.train_mse;
      since_best = 0;
    } else if (++since_best >= options.patience_checks) {
      break;
    }
  }
  result.validation_mse = best;
  return best_model;
}

}  // namespace

TrainResult Mlp::train(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                       const MlpOptions& options, const TrainProgress& progress) {
  options.validate();
  require(X.rows() >= 10, "mlp: need at least 10 samples, got {}", X.rows());
  require(X.rows() == Y.rows(), "mlp: {} input rows but {} label rows", X.rows(), Y.rows());
  require(X.cols() >= 1 && Y.cols() >= 1, "mlp: empty inputs or labels");
  require(X.allFinite() && Y.allFinite(), "mlp: the training data holds NaN or infinity");
  const auto t0 = SteadyClock::now();

  const Split raw = validation_split(X, Y, options);
  // Scaling from the training split only.
  inputs_ = static_cast<int>(X.cols());
  outputs_ = static_cast<int>(Y.cols());
  fit_scaling(raw.Xt, raw.Yt);
  const Split scaled{scale_in(raw.Xt), scale_out(raw.Yt), scale_in(raw.Xv), scale_out(raw.Yv)};

  layers_ = {inputs_, options.hidden[0], options.hidden[1], outputs_};
  const int check = std::min(options.epochs_per_check, options.max_epochs);
  const cv::Ptr<cv::ml::ANN_MLP> model = make_model(layers_, options, check);
  impl_->model = model;
  const auto data = cv::ml::TrainData::create(to_float_mat(scaled.Xt), cv::ml::ROW_SAMPLE,
                                              to_float_mat(scaled.Yt));

  // OpenCV draws the initial weights and the backprop sample order from theRNG().
  cv::theRNG().state = options.seed;
  TrainResult result;
  result.train_samples = static_cast<int>(raw.Xt.rows());
  result.validation_samples = static_cast<int>(raw.Xv.rows());
  const std::string best_model = train_until_stalled(
      model, data, check, scaled, [this](const Eigen::MatrixXd& Xs) { return raw_predict(Xs); },
      options, progress, result);
  impl_->model = from_string_model(best_model);
  const Eigen::MatrixXd err = predict_rows(raw.Xv) - raw.Yv;
  for (Eigen::Index c = 0; c < err.cols(); ++c)
    result.validation_rms.push_back(std::sqrt(err.col(c).squaredNorm() / double(err.rows())));
  result.seconds = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  return result;
}

Eigen::VectorXd Mlp::predict(const Eigen::VectorXd& x) const {
  require(trained(), "mlp: predict() on a network that is not trained");
  require(x.size() == inputs_, "mlp: input has {} values, the network takes {}", x.size(), inputs_);
  return predict_rows(x.transpose()).row(0).transpose();
}

Eigen::MatrixXd Mlp::predict_rows(const Eigen::MatrixXd& X) const {
  require(trained(), "mlp: predict() on a network that is not trained");
  require(X.cols() == inputs_, "mlp: input has {} values, the network takes {}", X.cols(), inputs_);
  return unscale_out(raw_predict(scale_in(X)));
}

void Mlp::save(const std::string& path) const {
  require(trained(), "mlp: cannot save a network that is not trained");
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    require(fs.isOpened(), "cannot write model '{}'", path);
    auto mat = [](const Eigen::VectorXd& v) {
      cv::Mat m(1, static_cast<int>(v.size()), CV_64F);
      for (Eigen::Index i = 0; i < v.size(); ++i) m.at<double>(static_cast<int>(i)) = v[i];
      return m;
    };
    fs << "visnav_mlp"
       << "{";
    fs << "format" << kFormat << "inputs" << inputs_ << "outputs" << outputs_;
    fs << "in_mean" << mat(in_mean_) << "in_std" << mat(in_std_);
    fs << "out_mid" << mat(out_mid_) << "out_half" << mat(out_half_);
    fs << "network"
       << "{";
    impl_->model->write(fs);
    fs << "}"
       << "}";
    fs.release();
  } catch (const cv::Exception& e) {
    fail("cannot write model '{}': {}", path, e.err);
  }
}

Mlp Mlp::load(const std::string& path, int expected_inputs, int expected_outputs) {
  Mlp m;
  try {
    // Checked first: OpenCV logs a line of its own for a file it cannot open.
    require(std::filesystem::is_regular_file(path), "cannot read model '{}': no such file", path);
    cv::FileStorage fs;
    require(fs.open(path, cv::FileStorage::READ), "cannot read model '{}'", path);
    const cv::FileNode root = fs["visnav_mlp"];
    require(root.isMap(), "model '{}' is not a visnav network (no 'visnav_mlp' map)", path);
    require(root["format"].isString() && root["format"].string() == kFormat,
            "model '{}': format is not '{}'", path, kFormat);
    require(root["inputs"].isInt() && root["outputs"].isInt(),
            "model '{}': no integer 'inputs'/'outputs'", path);
    m.inputs_ = static_cast<int>(root["inputs"]);
    m.outputs_ = static_cast<int>(root["outputs"]);
    require(m.inputs_ >= 1 && m.inputs_ <= 100000 && m.outputs_ >= 1 && m.outputs_ <= 100000,
            "model '{}': impossible sizes {} -> {}", path, m.inputs_, m.outputs_);
    m.in_mean_ = read_vector(root, "in_mean", m.inputs_, path);
    m.in_std_ = read_vector(root, "in_std", m.inputs_, path);
    m.out_mid_ = read_vector(root, "out_mid", m.outputs_, path);
    m.out_half_ = read_vector(root, "out_half", m.outputs_, path);
    require((m.in_std_.array() > 0).all() && (m.out_half_.array() > 0).all(),
            "model '{}': non-positive scale", path);

    // Check the network's structure before handing it to ANN_MLP::read, which trusts it.
    const cv::FileNode net = root["network"];
    require(net.isMap(), "model '{}': no 'network'", path);
    // ANN_MLP writes its sizes, scales and weights as plain sequences of numbers.
    auto numbers = [&](const cv::FileNode& n, std::size_t size, const std::string& what) {
      require(n.isSeq() && n.size() == size, "model '{}': 'network.{}' must hold {} numbers", path,
              what, size);
      std::vector<double> v;
      for (const auto& e : n) {
        require(e.isReal() || e.isInt(), "model '{}': 'network.{}' holds a non-number", path, what);
        v.push_back(static_cast<double>(e));
        require(std::isfinite(v.back()), "model '{}': 'network.{}' is not finite", path, what);
      }
      return v;
    };
    const cv::FileNode ls = net["layer_sizes"];
    require(ls.isSeq() && ls.size() >= 3, "model '{}': no usable 'network.layer_sizes'", path);
    for (const double s : numbers(ls, ls.size(), "layer_sizes")) {
      require(s >= 1 && s <= 100000 && s == std::floor(s), "model '{}': impossible layer size {}",
              path, s);
      m.layers_.push_back(static_cast<int>(s));
    }
    require(m.layers_.front() == m.inputs_ && m.layers_.back() == m.outputs_,
            "model '{}': layer sizes {} do not match {} inputs -> {} outputs", path,
            fmt::join(m.layers_, ","), m.inputs_, m.outputs_);
    const cv::FileNode w = net["weights"];
    require(w.isSeq() && w.size() == m.layers_.size() - 1,
            "model '{}': 'network.weights' must hold {} layers", path, m.layers_.size() - 1);
    for (std::size_t i = 1; i < m.layers_.size(); ++i)
      numbers(
          w[static_cast<int>(i - 1)],
          static_cast<std::size_t>(m.layers_[i - 1] + 1) * static_cast<std::size_t>(m.layers_[i]),
          fmt::format("weights[{}]", i - 1));
    numbers(net["input_scale"], 2 * static_cast<std::size_t>(m.inputs_), "input_scale");
    numbers(net["output_scale"], 2 * static_cast<std::size_t>(m.outputs_), "output_scale");
    numbers(net["inv_output_scale"], 2 * static_cast<std::size_t>(m.outputs_), "inv_output_scale");
    m.impl_->model = cv::ml::ANN_MLP::create();
    m.impl_->model->read(net);
    require(m.impl_->model->isTrained(), "model '{}': the network is not trained", path);
  } catch (const cv::Exception& e) {
    fail("model '{}' is corrupted: {}", path, e.err);
  }
  if (expected_inputs > 0)
    require(m.inputs_ == expected_inputs, "model '{}' takes {} inputs, expected {}", path,
            m.inputs_, expected_inputs);
  if (expected_outputs > 0)
    require(m.outputs_ == expected_outputs, "model '{}' gives {} outputs, expected {}", path,
            m.outputs_, expected_outputs);
  const Eigen::VectorXd probe = m.predict(m.in_mean_);
  require(probe.allFinite(), "model '{}' predicts non-finite values", path);
  return m;
}

}  // namespace visnav::learning

#include "visnav/learning/mlp.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"

namespace visnav::learning {
namespace {

namespace fs = std::filesystem;

// A known smooth 24 -> 3 map: sums of sines and products of the inputs.
Eigen::Vector3d smooth_map(const Eigen::VectorXd& x) {
  return {0.5 * std::sin(x.head(8).sum() / 3.0), 0.3 * x.segment(8, 8).mean() * x[0],
          0.4 * std::tanh(x.tail(8).sum() / 4.0 - x[3])};
}

void make_data(int n, std::uint64_t seed, Eigen::MatrixXd& X, Eigen::MatrixXd& Y) {
  Rng rng(seed);
  X.resize(n, 24);
  Y.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 24; ++j) X(i, j) = rng.uniform(-1, 1);
    Y.row(i) = smooth_map(X.row(i).transpose()).transpose();
  }
}

double label_rms(const Eigen::MatrixXd& Y) {
  return std::sqrt((Y.rowwise() - Y.colwise().mean()).squaredNorm() / double(Y.size()));
}

class MlpTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("visnav_mlp_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(MlpTest, LearnsASmooth24To3MapWithRprop) {
  Eigen::MatrixXd X, Y, Xtest, Ytest;
  make_data(3000, 1, X, Y);
  make_data(500, 2, Xtest, Ytest);
  Mlp mlp;
  MlpOptions o;
  o.hidden = {20, 20};
  o.max_epochs = 400;
  int calls = 0;
  const TrainResult r = mlp.train(X, Y, o, [&](int, int, double, double) { ++calls; });
  const double rms =
      std::sqrt((mlp.predict_rows(Xtest) - Ytest).squaredNorm() / double(Ytest.size()));
  // Stated error: RMS on unseen samples below 20 % of the labels' spread (0.19; measured 0.029).
  EXPECT_LT(rms, 0.20 * label_rms(Ytest)) << "rms " << rms << " spread " << label_rms(Ytest);
  EXPECT_GT(calls, 0);
  EXPECT_EQ(r.validation_samples, 600);
  EXPECT_EQ(r.train_samples, 2400);
  ASSERT_FALSE(r.curve.empty());
  EXPECT_LT(r.validation_mse, r.curve.front().validation_mse);  // it learned something
  EXPECT_EQ(r.validation_rms.size(), 3u);
}

TEST_F(MlpTest, BackpropAlsoLearnsAndControlUntrainedPredictorIsWorse) {
  Eigen::MatrixXd X, Y, Xtest, Ytest;
  make_data(2000, 3, X, Y);
  make_data(400, 4, Xtest, Ytest);
  Mlp mlp;
  MlpOptions o;
  o.method = TrainMethod::kBackprop;
  o.learning_rate = 0.01;
  o.max_epochs = 150;
  mlp.train(X, Y, o);
  const double rms =
      std::sqrt((mlp.predict_rows(Xtest) - Ytest).squaredNorm() / double(Ytest.size()));
  EXPECT_LT(rms, 0.25 * label_rms(Ytest));
  // Control: predicting the mean is at the labels' spread.
  EXPECT_GT(label_rms(Ytest), 0.1);
}

TEST_F(MlpTest, SaveLoadGivesIdenticalOutputs) {
  Eigen::MatrixXd X, Y;
  make_data(500, 5, X, Y);
  Mlp mlp;
  MlpOptions o;
  o.max_epochs = 50;
  mlp.train(X, Y, o);
  mlp.save(file("m.yml"));
  const Mlp back = Mlp::load(file("m.yml"), 24, 3);
  const Eigen::MatrixXd a = mlp.predict_rows(X.topRows(50)), b = back.predict_rows(X.topRows(50));
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  const Mlp copy = back;  // deep copy through serialisation
  EXPECT_EQ((copy.predict_rows(X.topRows(50)) - a).cwiseAbs().maxCoeff(), 0.0);
  // One sample through predict() equals its row (the output matrix, not an index).
  EXPECT_EQ((back.predict(X.row(7).transpose()) - a.row(7).transpose()).norm(), 0.0);
  EXPECT_NE(a.row(0), a.row(1));
}

TEST_F(MlpTest, BadModelFilesThrowVisnavError) {
  Eigen::MatrixXd X, Y;
  make_data(300, 6, X, Y);
  Mlp mlp;
  MlpOptions o;
  o.max_epochs = 20;
  mlp.train(X, Y, o);
  mlp.save(file("good.yml"));
  std::ifstream in(file("good.yml"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(file(name)) << body;
    return file(name);
  };
  EXPECT_NO_THROW(Mlp::load(file("good.yml"), 24, 3));
  EXPECT_THROW(Mlp::load(file("missing.yml")), Error);
  EXPECT_THROW(Mlp::load(write("empty.yml", "")), Error);
  EXPECT_THROW(Mlp::load(write("garbage.yml", "%YAML:1.0\n{{{[[[ not yaml ::\n")), Error);
  EXPECT_THROW(Mlp::load(write("other.yml", "%YAML:1.0\nfoo: 1\n")), Error);
  for (double frac : {0.2, 0.5, 0.8, 0.95, 0.99})
    EXPECT_THROW(Mlp::load(write("trunc.yml", text.substr(0, std::size_t(frac * text.size())))),
                 Error)
        << "truncated at " << frac;
  // Corrupted: a weight replaced by text, a number made non-finite.
  std::string bad = text;
  const auto w = bad.find("weights");
  ASSERT_NE(w, std::string::npos);
  const auto digit = bad.find_first_of("0123456789", w);
  bad.replace(digit, 1, "x");
  EXPECT_THROW(Mlp::load(write("corrupt.yml", bad)), Error);
  // Mismatched: the network takes 24 inputs, the caller expects 12.
  EXPECT_THROW(Mlp::load(file("good.yml"), 12, 3), Error);
  // Inconsistent header: inputs says 12 but the layers say 24.
  std::string hdr = text;
  hdr.replace(hdr.find("inputs: 24"), 10, "inputs: 12");
  EXPECT_THROW(Mlp::load(write("hdr.yml", hdr)), Error);
}

TEST_F(MlpTest, BadTrainingInputThrows) {
  Mlp mlp;
  MlpOptions o;
  EXPECT_THROW(mlp.train(Eigen::MatrixXd(5, 3), Eigen::MatrixXd(5, 1), o), Error);
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(20, 3), Y = Eigen::MatrixXd::Random(20, 1);
  X(3, 1) = std::nan("");
  EXPECT_THROW(mlp.train(X, Y, o), Error);
  EXPECT_THROW(mlp.train(Eigen::MatrixXd::Random(20, 3), Eigen::MatrixXd::Random(19, 1), o), Error);
  o.hidden = {0, 3};
  EXPECT_THROW(mlp.train(Eigen::MatrixXd::Random(20, 3), Y, o), Error);
  EXPECT_THROW(mlp.predict(Eigen::VectorXd::Zero(3)), Error);  // not trained
}

}  // namespace
}  // namespace visnav::learning

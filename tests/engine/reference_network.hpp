#pragma once
// An independent, deliberately plain implementation of the network in
// double precision, reading the tensors in PyTorch's row-major layout
// through the loader's table, and blending the experts' *weights* before
// multiplying (the paper's eqs. 2 and 4 as written). The engine's batched
// float code is checked against it.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "weights/tensor_layout.hpp"

namespace deixis::testing {

class ReferenceNetwork {
 public:
  explicit ReferenceNetwork(const ModelWeights& m) {
    ModelWeights copy = m;
    for (const weights::TensorView& v : weights::tensor_views(copy)) {
      std::vector<double>& t = tensors_[std::string(v.name)];
      for (int k = 0; k < v.size(); ++k) t.push_back(v.at(k));
    }
  }

  using Vec = std::vector<double>;
  using Seq = std::vector<Vec>;

  // torch.nn.GRU, one layer, zero initial state.
  Seq gru_layer(const std::string& prefix, int layer, const Seq& x, int hidden) const {
    const std::string l = std::to_string(layer);
    const Vec& wih = t(prefix + ".weight_ih_l" + l);
    const Vec& whh = t(prefix + ".weight_hh_l" + l);
    const Vec& bih = t(prefix + ".bias_ih_l" + l);
    const Vec& bhh = t(prefix + ".bias_hh_l" + l);
    const int in = static_cast<int>(x[0].size());
    Vec h(hidden, 0.0);
    Seq out;
    for (const Vec& xt : x) {
      Vec gi(3 * hidden), gh(3 * hidden);
      for (int r = 0; r < 3 * hidden; ++r) {
        gi[r] = bih[r];
        gh[r] = bhh[r];
        for (int c = 0; c < in; ++c) gi[r] += wih[r * in + c] * xt[c];
        for (int c = 0; c < hidden; ++c) gh[r] += whh[r * hidden + c] * h[c];
      }
      Vec hn(hidden);
      for (int j = 0; j < hidden; ++j) {
        const double r = 1.0 / (1.0 + std::exp(-(gi[j] + gh[j])));
        const double z = 1.0 / (1.0 + std::exp(-(gi[hidden + j] + gh[hidden + j])));
        const double n = std::tanh(gi[2 * hidden + j] + r * gh[2 * hidden + j]);
        hn[j] = (1 - z) * n + z * h[j];
      }
      h = hn;
      out.push_back(h);
    }
    return out;
  }

  Seq gru2(const std::string& prefix, const Seq& x, int hidden) const {
    return gru_layer(prefix, 1, gru_layer(prefix, 0, x, hidden), hidden);
  }

  Vec gate(const Seq& targets, int t) const {
    const Vec logits = gru2("gating_network.gru", targets, 6)[static_cast<std::size_t>(t)];
    double mx = logits[0];
    for (double v : logits) mx = std::max(mx, v);
    Vec w(6);
    double sum = 0;
    for (int e = 0; e < 6; ++e) sum += (w[e] = std::exp(logits[e] - mx));
    for (double& v : w) v /= sum;
    return w;
  }

  // h = ELU(BN(x W0 + b0)), out = h W1 + b1 with W, b blended by w.
  Vec moe(const std::string& prefix, const Vec& x, const Vec& w, int hidden, int outputs) const {
    const int in = static_cast<int>(x.size());
    const Vec& w1 = t(prefix + ".w_l1");
    const Vec& b1 = t(prefix + ".b_l1");
    const Vec& w2 = t(prefix + ".w_l2");
    const Vec& b2 = t(prefix + ".b_l2");
    Vec h(hidden, 0.0), out(outputs, 0.0);
    for (int j = 0; j < hidden; ++j) {
      double acc = 0;
      for (int e = 0; e < 6; ++e) {
        double blended_b = w[e] * b1[e * hidden + j];
        acc += blended_b;
        for (int i = 0; i < in; ++i) acc += w[e] * w1[(e * in + i) * hidden + j] * x[i];
      }
      const double bn = (acc - t(prefix + ".bn.running_mean")[j]) /
                            std::sqrt(t(prefix + ".bn.running_var")[j] + 1e-5) * t(prefix + ".bn.weight")[j] +
                        t(prefix + ".bn.bias")[j];
      h[j] = bn > 0 ? bn : std::exp(bn) - 1;
    }
    for (int j = 0; j < outputs; ++j) {
      double acc = 0;
      for (int e = 0; e < 6; ++e) {
        acc += w[e] * b2[e * outputs + j];
        for (int i = 0; i < hidden; ++i) acc += w[e] * w2[(e * hidden + i) * outputs + j] * h[i];
      }
      out[j] = acc;
    }
    return out;
  }

  Vec forward(const InputWindow& user, const InputWindow& avatar) const {
    Seq tu, ta;
    for (int t = 0; t < kWindowFrames; ++t) {
      tu.push_back({user(12, t), user(13, t), user(14, t)});
      ta.push_back({avatar(12, t), avatar(13, t), avatar(14, t)});
    }
    Seq sum;
    Vec last_avatar_gate;
    for (int t = 0; t < kWindowFrames; ++t) {
      Vec au(12), aa(12);
      for (int k = 0; k < 12; ++k) {
        au[k] = user(k, t);
        aa[k] = avatar(k, t);
      }
      const Vec gu = gate(tu, t), ga = gate(ta, t);
      const Vec zu = moe("angle_encoder", au, gu, 16, 16), za = moe("angle_encoder", aa, ga, 16, 16);
      Vec s(16);
      for (int k = 0; k < 16; ++k) s[k] = zu[k] + za[k];
      sum.push_back(s);
      last_avatar_gate = ga;
    }
    Vec motion_in = gru2("gru", sum, 16).back();
    motion_in.push_back(avatar(15, kWindowFrames - 1));
    return moe("motion_decoder", motion_in, last_avatar_gate, 16, 21);
  }

 private:
  const Vec& t(const std::string& name) const { return tensors_.at(name); }
  std::map<std::string, Vec> tensors_;
};

}  // namespace deixis::testing

// Function-preserving growth (vmpc/predictor/grow.h; docs/design.md, "Growing
// the predictor"): each parameter of the grown network is computed from the
// trained one's by how its output and input channels map to the old ones.
#include "vmpc/predictor/grow.h"

#include <torch/torch.h>

#include <map>
#include <optional>
#include <set>
#include <vector>

#include "vmpc/core/error.h"
#include "vmpc/core/text.h"

namespace vmpc::predictor {
namespace {

// The channels of one tensor dimension: new channel j is old channel src[j],
// or new (-1: no weight from or to it); old_size is the old dimension's size.
struct Space {
  std::vector<int64_t> src;
  int64_t old_size = 0;
};

Space Same(int64_t n) {
  Space s{std::vector<int64_t>(static_cast<size_t>(n)), n};
  for (int64_t j = 0; j < n; ++j) s.src[static_cast<size_t>(j)] = j;
  return s;
}

Space Copies(int64_t old, int64_t now) {
  Space s{std::vector<int64_t>(static_cast<size_t>(now)), old};
  for (int64_t j = 0; j < now; ++j) s.src[static_cast<size_t>(j)] = j % old;
  return s;
}

Space Added(int64_t n) { return Space{std::vector<int64_t>(static_cast<size_t>(n), -1), 0}; }

// the channels of a concatenation, in order
Space Cat(std::initializer_list<Space> parts) {
  Space s;
  for (const Space& p : parts) {
    for (int64_t c : p.src) s.src.push_back(c < 0 ? -1 : c + s.old_size);
    s.old_size += p.old_size;
  }
  return s;
}

// How one parameter is computed: dimension 0 from `out`; for a weight that
// reads channels, dimension 1 from `in` (the shares of duplicated inputs).
struct Rule {
  Space out;
  std::optional<Space> in;
};

torch::Tensor Index(const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); }

// The grown parameter from the old one by its rule (kernels centred in zeros).
torch::Tensor Transfer(const torch::Tensor& old, const torch::Tensor& like, const Rule& rule, double noise,
                       at::Generator& gen) {
  torch::Tensor w = old.index_select(0, Index(rule.out.src));
  if (rule.in) {
    const auto& src = rule.in->src;
    const int64_t O = w.size(0), I = static_cast<int64_t>(src.size()), C = rule.in->old_size;
    std::vector<int64_t> clamped(src.size());
    std::vector<float> count(static_cast<size_t>(C), 0.0f), known(src.size());
    for (size_t j = 0; j < src.size(); ++j) {
      clamped[j] = std::max<int64_t>(src[j], 0);
      known[j] = src[j] >= 0 ? 1.0f : 0.0f;
      if (src[j] >= 0) count[static_cast<size_t>(src[j])] += 1;
    }
    w = w.index_select(1, Index(clamped));
    // each old input channel's weight split among its copies: shares
    // (1 + noise·u) / copies with the u of one channel's copies summing to zero
    const auto idx = Index(clamped).unsqueeze(0).expand({O, I});
    const auto mask = torch::tensor(known).unsqueeze(0);
    auto u = (at::rand({O, I}, gen) * 2 - 1) * mask;
    const auto copies = torch::tensor(count).clamp_min(1);
    const auto mean = torch::zeros({O, C}).scatter_add(1, idx, u) / copies;
    u = u - mean.gather(1, idx);
    auto share = (1 + noise * u) / copies.index_select(0, Index(clamped)).unsqueeze(0) * mask;
    for (int64_t d = 2; d < w.dim(); ++d) share = share.unsqueeze(-1);
    w = w * share.to(w.dtype());
  }
  torch::Tensor out = torch::zeros_like(like);
  torch::Tensor centre = out;
  for (int64_t d = 2; d < w.dim(); ++d) {
    const int64_t pad = (out.size(d) - w.size(d)) / 2;
    centre = centre.narrow(d, pad, w.size(d));
  }
  centre.copy_(w);
  return out;
}

// Every parameter's rule, by its name in named_parameters().
void AddRules(const VideoPredictorOptions& from, const VideoPredictorOptions& to, const std::string& prefix,
              std::map<std::string, Rule>* rules) {
  if (!from.shared_views()) {
    for (int64_t v = 0; v < from.num_cameras(); ++v) {
      VideoPredictorOptions f = from, t = to;
      f.shared_views(true).num_cameras(1).camera_embedding(0);
      t.shared_views(true).num_cameras(1).camera_embedding(0);
      AddRules(f, t, prefix + "views." + std::to_string(v) + ".", rules);
    }
    return;
  }
  auto add = [&](const std::string& name, const Space& out, const std::optional<Space>& in) {
    (*rules)[prefix + name + ".weight"] = Rule{out, in};
    (*rules)[prefix + name + ".bias"] = Rule{out, std::nullopt};
  };
  const auto& eo = from.encoder_widths();
  const auto& en = to.encoder_widths();
  const auto L = static_cast<int64_t>(eo.size());
  std::vector<Space> E;
  for (int64_t i = 0; i < L; ++i) E.push_back(Copies(eo[i], en[i]));
  const Space cond = Cat({Same(4 + 5 + from.camera_embedding()), from.nz() == to.nz() ? Same(to.nz()) : Added(to.nz())});
  // the first convolution's input frames; previous_frame_input added: the frame before starts with zero weights
  const Space frames = from.previous_frame_input() ? Same(6)
                       : to.previous_frame_input() ? Cat({Same(3), Added(3)})
                                                   : Same(3);
  for (int64_t i = 0; i < L; ++i) {
    const std::string n = std::to_string(i);
    add("enc_convs." + n, E[i], i == 0 ? frames : E[i - 1]);
    // condition_all_levels added: the levels' new condition inputs start with zero weights
    const Space new_cond = Added(static_cast<int64_t>(cond.src.size()));
    const Space lstm_in = i == L - 1 || from.condition_all_levels() ? Cat({E[i], cond})
                          : to.condition_all_levels()              ? Cat({E[i], new_cond})
                                                                   : E[i];
    if (from.encoder_lstm()[i]) {
      const Space gates = Cat({E[i], E[i], E[i], E[i]});
      add("enc_lstms." + n + ".gates", gates, Cat({lstm_in, E[i]}));
      add("enc_lstms." + n + ".norm", gates, std::nullopt);
    } else {
      add("enc_lstms." + n, E[i], lstm_in);
    }
  }
  // an added conv-LSTM the trained network has: its hidden channels are the level's
  auto added_lstm = [&](const std::string& id, const Space& c) {
    const Space gates = Cat({c, c, c, c});
    add(id + "_lstm.gates", gates, Cat({c, c}));
    add(id + "_lstm.norm", gates, std::nullopt);
    (*rules)[prefix + id + "_scale"] = Rule{c, std::nullopt};
  };
  for (int64_t i = 0; i < L; ++i)
    if (HasAddedLstm(from.encoder_added_lstm(), i)) added_lstm("enc_added_" + std::to_string(i), E[i]);
  Space d = E[L - 1];
  for (int64_t j = 0; j + 1 < L; ++j) {
    const Space dj = Copies(from.decoder_widths()[j], to.decoder_widths()[j]);
    add("dec_convs." + std::to_string(j), dj, Cat({d, E[L - 2 - j]}));
    if (HasAddedLstm(from.decoder_added_lstm(), j)) added_lstm("dec_added_" + std::to_string(j), dj);
    d = dj;
  }
  const int64_t masks = (from.transform() == "flow" ? 2 * from.num_flows() : from.num_cdna_kernels()) + 2;
  add("flow_head", Same(4 * from.num_flows()), d);
  add("mask_head", Same(masks), d);
  if (from.full_res_head() > 0) {
    add("full_res_conv", Same(from.full_res_head()), Cat({d, Same(3)}));
    add("full_res_out", Same(masks + 4 * from.num_flows()), Same(from.full_res_head()));
  }
  if (from.carry_flows()) add("carry_head", Same(4 * from.num_flows()), Same(2));
  add("cdna_head", Same(from.num_cdna_kernels() * from.cdna_kernel_size() * from.cdna_kernel_size()), E[L - 1]);
  add("state_head", Same(5), E[L - 1]);
  (*rules)[prefix + "camera_embedding.weight"] = Rule{Same(from.num_cameras()), std::nullopt};
  if (from.nz() == 0) return;  // the latent's networks are new: initialised as a new network's
  const int64_t q_levels = std::min<int64_t>(L, 3);
  for (int64_t i = 0; i < q_levels; ++i) {
    add("q_convs." + std::to_string(i), E[i], i == 0 ? Same(6) : E[i - 1]);
    add("p_convs." + std::to_string(i), E[i], i == 0 ? Same(3) : E[i - 1]);
  }
  add("q_head", Same(2 * from.nz()), E[q_levels - 1]);
  const int64_t ph = from.prior_hidden();
  (*rules)[prefix + "p_lstm.weight_ih"] = Rule{Same(4 * ph), E[q_levels - 1]};
  (*rules)[prefix + "p_lstm.weight_hh"] = Rule{Same(4 * ph), Same(ph)};
  (*rules)[prefix + "p_lstm.bias_ih"] = Rule{Same(4 * ph), std::nullopt};
  (*rules)[prefix + "p_lstm.bias_hh"] = Rule{Same(4 * ph), std::nullopt};
  add("p_head", Same(2 * from.nz()), Same(ph));
}

}  // namespace

void CheckGrowth(const VideoPredictorOptions& f, const VideoPredictorOptions& t, const std::string& where) {
  auto same = [&](const char* key, const auto& a, const auto& b) {
    VMPC_CHECK(a == b, where, ": ", key, " must stay ", a, " to grow the trained network (got ", b,
               "); growth widens levels, enlarges kernels, adds conv-LSTMs, a full-resolution head, the condition at "
               "every level, the previous frame as an input, the flows carried on and a latent, nothing else");
  };
  same("model.num_cameras", f.num_cameras(), t.num_cameras());
  same("model.height", f.height(), t.height());
  same("model.width", f.width(), t.width());
  same("model.transform", f.transform(), t.transform());
  same("model.num_flows", f.num_flows(), t.num_flows());
  same("model.num_cdna_kernels", f.num_cdna_kernels(), t.num_cdna_kernels());
  same("model.cdna_kernel_size", f.cdna_kernel_size(), t.cdna_kernel_size());
  same("model.layer_norm", f.layer_norm(), t.layer_norm());
  same("model.camera_embedding", f.camera_embedding(), t.camera_embedding());
  same("model.shared_views", f.shared_views(), t.shared_views());
  same("model.encoder_lstm", ListString(f.encoder_lstm()), ListString(t.encoder_lstm()));
  const auto& eo = f.encoder_widths();
  const auto& en = t.encoder_widths();
  VMPC_CHECK(eo.size() == en.size(), where, ": model.encoder_widths ", ListString(en), " has ", en.size(),
             " levels, the trained network ", ListString(eo), " has ", eo.size(), "; growth keeps the levels");
  for (size_t i = 0; i < eo.size(); ++i) {
    VMPC_CHECK(en[i] >= eo[i], where, ": model.encoder_widths ", ListString(en), " is narrower than the trained ",
               ListString(eo), " at level ", i, "; growth only widens");
    VMPC_CHECK(!f.encoder_lstm()[i] || en[i] % eo[i] == 0, where, ": model.encoder_widths ", ListString(en),
               ": the conv-LSTM at level ", i, " grows by a whole multiple of its width ", eo[i], " (its layer norm "
               "must see every value equally often), got ", en[i]);
  }
  // added conv-LSTMs: new ones start adding zero; one the trained network has stays
  auto added = [&](const char* key, const std::vector<int64_t>& a, const std::vector<int64_t>& b,
                   const std::vector<int64_t>& old_w, const std::vector<int64_t>& new_w) {
    for (size_t i = 0; i < old_w.size(); ++i) {
      const bool had = HasAddedLstm(a, static_cast<int64_t>(i));
      VMPC_CHECK(!had || HasAddedLstm(b, static_cast<int64_t>(i)), where, ": ", key, " ", ListString(b),
                 " removes the trained network's added conv-LSTM at level ", i, " (", ListString(a),
                 "); growth only adds");
      VMPC_CHECK(!had || i >= new_w.size() || new_w[i] % old_w[i] == 0, where, ": the added conv-LSTM at level ", i,
                 " (", key, ") grows by a whole multiple of its width ", old_w[i], ", got ", new_w[i]);
    }
  };
  added("model.encoder_added_lstm", f.encoder_added_lstm(), t.encoder_added_lstm(), eo, en);
  added("model.decoder_added_lstm", f.decoder_added_lstm(), t.decoder_added_lstm(), f.decoder_widths(),
        t.decoder_widths());
  const auto& dn = t.decoder_widths();
  for (size_t j = 0; j < f.decoder_widths().size() && j < dn.size(); ++j)
    VMPC_CHECK(dn[j] >= f.decoder_widths()[j], where, ": model.decoder_widths ", ListString(dn),
               " is narrower than the trained ", ListString(f.decoder_widths()), " at level ", j, "; growth only widens");
  VMPC_CHECK(t.kernel_size() >= f.kernel_size(), where, ": model.kernel_size ", t.kernel_size(),
             " is smaller than the trained network's ", f.kernel_size(), "; growth only enlarges kernels");
  VMPC_CHECK(f.full_res_head() == 0 || t.full_res_head() == f.full_res_head(), where, ": model.full_res_head must stay ",
             f.full_res_head(), " (a full-resolution head can be added, not resized), got ", t.full_res_head());
  VMPC_CHECK(!f.condition_all_levels() || t.condition_all_levels(), where,
             ": model.condition_all_levels must stay true (the trained network reads the action at every level; "
             "growth only adds inputs)");
  VMPC_CHECK(!f.previous_frame_input() || t.previous_frame_input(), where,
             ": model.previous_frame_input must stay true (the trained network reads the frame before; growth only "
             "adds inputs)");
  VMPC_CHECK(!f.carry_flows() || t.carry_flows(), where,
             ": model.carry_flows must stay true (the trained network carries its flows on; growth only adds inputs)");
  VMPC_CHECK(f.nz() == 0 || t.nz() == f.nz(), where, ": model.nz must stay ", f.nz(),
             " (a latent can be added to a deterministic network, not resized), got ", t.nz());
  if (f.nz() > 0) {
    same("model.prior", f.prior(), t.prior());
    if (f.prior() == "learned") same("model.prior_hidden", f.prior_hidden(), t.prior_hidden());
  }
}

VideoPredictor GrowPredictor(VideoPredictor& source, const VideoPredictorOptions& to, const GrowOptions& o) {
  CheckGrowth(source->options, to, "growing the predictor");
  VMPC_CHECK(o.split_noise >= 0 && o.split_noise < 1, "growing the predictor: the split noise must be in [0, 1), got ",
             o.split_noise);
  torch::manual_seed(o.seed);  // the new modules' initial weights
  VideoPredictor grown(to);
  std::map<std::string, Rule> rules;
  AddRules(source->options, to, "", &rules);
  const auto old_params = source->named_parameters();
  auto gen = at::make_generator<at::CPUGeneratorImpl>(o.seed);
  torch::NoGradGuard no_grad;
  std::set<std::string> used;
  for (auto& p : grown->named_parameters()) {
    const torch::Tensor* old = old_params.find(p.key());
    if (old == nullptr) {
      // only the latent's networks, added conv-LSTMs, a full-resolution head and
      // the carried flows' convolution may be new: they keep a new network's
      // initialisation (the added cells' scales, the head's output and the
      // carried flows' weights start at zero)
      const bool added_lstm = p.key().find("_added_") != std::string::npos;
      const bool full_res = p.key().find("full_res_") != std::string::npos && source->options.full_res_head() == 0;
      const bool carry = p.key() == "carry_head.weight" && !source->options.carry_flows();
      VMPC_CHECK(added_lstm || full_res || carry || (source->options.nz() == 0 && to.nz() > 0),
                 "internal: growing the predictor: no trained weights for ", p.key());
      continue;
    }
    const auto rule = rules.find(p.key());
    VMPC_CHECK(rule != rules.end(), "internal: growing the predictor: no rule for ", p.key());
    p.value().copy_(Transfer(old->to(torch::kCPU), p.value().to(torch::kCPU), rule->second, o.split_noise, gen));
    used.insert(p.key());
  }
  for (const auto& p : old_params)
    VMPC_CHECK(used.count(p.key()) == 1, "internal: growing the predictor: the trained weights ", p.key(),
               " have no place in the grown network");
  grown->to(source->parameters().front().device());
  return grown;
}

}  // namespace vmpc::predictor

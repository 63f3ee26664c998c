#include "tnr/envelope_model.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tnr/atomic_file.hpp"

namespace tnr::tools {

bool save_envelope_model(const std::filesystem::path& file, const EnvelopeModel& m, std::string& error) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.data.X.rows(); ++i) {
    std::vector<double> r;
    for (Eigen::Index k = 0; k < m.data.X.cols(); ++k) r.push_back(m.data.X(i, k));
    rows.push_back(r);
  }
  const nlohmann::json j = {{"format", "tnr-envelope-model"},
                            {"version", 1},
                            {"target", to_string(m.target)},
                            {"descriptor", std::string(loc::envelope::to_string(m.descriptor))},
                            {"theta", {{"l_a", m.theta.l_a}, {"l_d", m.theta.l_d}, {"l_c", m.theta.l_c},
                                       {"sigma_f", m.theta.sigma_f}, {"sigma_n", m.theta.sigma_n}}},
                            {"log_marginal_likelihood", m.log_likelihood},
                            {"success_quality", m.success_quality},
                            {"n", m.data.X.rows()},
                            {"X", rows},
                            {"y", std::vector<double>(m.data.y.data(), m.data.y.data() + m.data.y.size())}};
  return write_file_atomically(file, j.dump() + "\n", error);  // compact: the rows are most of it
}

bool load_envelope_model(const std::filesystem::path& file, EnvelopeModel& m, std::string& error) {
  const std::string f = file.string();
  std::ifstream in(file);
  if (!in) return error = "cannot read " + f, false;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
    if (j.value("format", "") != "tnr-envelope-model") return error = f + ": not a tnr envelope model (format)", false;
    const std::string target = j.value("target", "repeat");  // absent: written before pair models existed
    if (target != "repeat" && target != "localises") return error = f + ": target: \"repeat\" or \"localises\", not \"" + target + "\"", false;
    m.target = target == "repeat" ? RowTarget::Repeat : RowTarget::Localises;
    const auto d = loc::envelope::descriptor_from_string(j.at("descriptor").get<std::string>());
    if (!d) return error = f + ": descriptor: unknown \"" + j.at("descriptor").get<std::string>() + "\"", false;
    m.descriptor = *d;
    const auto& t = j.at("theta");
    m.theta = {t.at("l_a").get<double>(), t.at("l_d").get<double>(), t.at("l_c").get<double>(),
               t.at("sigma_f").get<double>(), t.at("sigma_n").get<double>()};
    for (const double v : m.theta.as_array())
      if (!(std::isfinite(v) && v > 0)) return error = f + ": theta: every value must be finite and > 0", false;
    m.log_likelihood = j.at("log_marginal_likelihood").get<double>();
    m.success_quality = j.at("success_quality").get<double>();
    const auto X = j.at("X").get<std::vector<std::vector<double>>>();
    const auto y = j.at("y").get<std::vector<double>>();
    const std::size_t width = loc::envelope::descriptor_size(m.descriptor) + 2;
    if (X.empty() || X.size() != y.size()) return error = f + ": X and y: as many rows, at least one", false;
    m.data.X.resize(static_cast<Eigen::Index>(X.size()), static_cast<Eigen::Index>(width));
    m.data.y.resize(static_cast<Eigen::Index>(y.size()));
    for (std::size_t i = 0; i < X.size(); ++i) {
      if (X[i].size() != width)
        return error = f + ": X row " + std::to_string(i) + ": " + std::to_string(X[i].size()) + " values, not " +
                       std::to_string(width) + " (the descriptor's + d + c)", false;
      for (std::size_t k = 0; k < width; ++k) {
        if (!std::isfinite(X[i][k])) return error = f + ": X row " + std::to_string(i) + ": not finite", false;
        m.data.X(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = X[i][k];
      }
      if (!std::isfinite(y[i])) return error = f + ": y row " + std::to_string(i) + ": not finite", false;
      m.data.y(static_cast<Eigen::Index>(i)) = y[i];
    }
  } catch (const nlohmann::json::exception& e) {
    return error = f + ": " + e.what(), false;
  }
  return true;
}

}  // namespace tnr::tools

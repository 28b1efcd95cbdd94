#include "framework/stats/symmetry_anova.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "framework/geometry/procrustes.h"
#include "framework/stats/distributions.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The consensus stops when it moves less than this (Frobenius norm at unit centroid size):
// near double precision, so that the sums of squares do not depend on where the iteration
// started (pose of the first configuration) to 1e-12.
constexpr double kConsensusTolerance = 1e-13;
constexpr int kMaxIterations = 1000;

[[noreturn]] void Fail(const std::string& what) { throw Error(ErrorKind::kData, "symmetry ANOVA: " + what); }

std::string Describe(const SymmetryObservation& o, size_t index) {
  return "observation " + std::to_string(index) + " (individual " + std::to_string(o.individual) + ", replicate " +
         std::to_string(o.replicate) + ")";
}

struct PairCounts {
  int pairs = 0;
  int midline = 0;
};

PairCounts CheckPartners(const std::vector<int>& partners) {
  const int points = static_cast<int>(partners.size());
  if (points < 3) Fail("need at least 3 landmarks, the mirror partner table has " + std::to_string(points));
  PairCounts counts;
  for (int i = 0; i < points; ++i) {
    const int partner = partners[static_cast<size_t>(i)];
    if (partner < 0 || partner >= points)
      Fail("point " + std::to_string(i) + " has no mirror partner in 0.." + std::to_string(points - 1) +
           " (midline points are their own partner)");
    if (partners[static_cast<size_t>(partner)] != i)
      Fail("mirror partners are not a pairing: point " + std::to_string(i) + " -> " + std::to_string(partner) +
           " but point " + std::to_string(partner) + " -> " + std::to_string(partners[static_cast<size_t>(partner)]));
    if (partner == i) ++counts.midline;
    if (partner > i) ++counts.pairs;
  }
  return counts;
}

// Checks the design is balanced and returns the slot of every observation:
// slots[individual][replicate] = index into observations.
std::vector<std::vector<size_t>> CheckDesign(const std::vector<SymmetryObservation>& observations, int points) {
  if (observations.empty()) Fail("no observations");
  int individuals = 0;
  for (size_t k = 0; k < observations.size(); ++k) {
    const SymmetryObservation& o = observations[k];
    if (o.individual < 0 || o.replicate < 0) Fail(Describe(o, k) + ": indices must be >= 0");
    individuals = std::max(individuals, o.individual + 1);
  }
  constexpr size_t kEmpty = std::numeric_limits<size_t>::max();
  std::vector<std::vector<size_t>> slots(static_cast<size_t>(individuals));
  for (size_t k = 0; k < observations.size(); ++k) {
    const SymmetryObservation& o = observations[k];
    std::vector<size_t>& replicates = slots[static_cast<size_t>(o.individual)];
    if (replicates.size() <= static_cast<size_t>(o.replicate)) replicates.resize(static_cast<size_t>(o.replicate) + 1, kEmpty);
    if (replicates[static_cast<size_t>(o.replicate)] != kEmpty)
      Fail("individual " + std::to_string(o.individual) + " has replicate " + std::to_string(o.replicate) + " twice");
    replicates[static_cast<size_t>(o.replicate)] = k;
  }
  for (int i = 0; i < individuals; ++i) {
    const std::vector<size_t>& replicates = slots[static_cast<size_t>(i)];
    if (replicates.empty()) Fail("individual " + std::to_string(i) + " has no observations (individuals must be 0.." +
                                 std::to_string(individuals - 1) + ")");
    for (size_t j = 0; j < replicates.size(); ++j)
      if (replicates[j] == kEmpty)
        Fail("individual " + std::to_string(i) + " has no replicate " + std::to_string(j) + " (replicates must be 0.." +
             std::to_string(replicates.size() - 1) + ")");
    if (replicates.size() != slots.front().size())
      Fail("unbalanced design: individual 0 has " + std::to_string(slots.front().size()) + " replicates, individual " +
           std::to_string(i) + " has " + std::to_string(replicates.size()) + "; every individual needs the same number");
  }
  if (individuals < 2) Fail("need at least 2 individuals, got " + std::to_string(individuals));
  if (slots.front().size() < 2)
    Fail("need at least 2 replicates per individual (the error term), got " + std::to_string(slots.front().size()));
  for (size_t k = 0; k < observations.size(); ++k) {
    const Points& c = observations[k].configuration;
    if (c.rows() != points)
      Fail(Describe(observations[k], k) + " has " + std::to_string(c.rows()) + " points; the mirror partner table has " +
           std::to_string(points));
    if (!c.allFinite()) Fail(Describe(observations[k], k) + " has a non-finite coordinate");
    if (Centred(c).norm() <= 0) Fail(Describe(observations[k], k) + " has all points equal (no shape)");
  }
  return slots;
}

// Centred, unit centroid size (the Frobenius norm of the centred points).
Points Normalised(const Points& points) {
  const Points centred = Centred(points);
  return centred / centred.norm();
}

// x -> -x, and every point takes its partner's label.
Points MirrorCopy(const Points& points, const std::vector<int>& partners) {
  const Points reflected = ReflectX(points);
  Points copy(points.rows(), 2);
  for (Eigen::Index i = 0; i < points.rows(); ++i) copy.row(partners[static_cast<size_t>(i)]) = reflected.row(i);
  return copy;
}

AnovaRow Row(double ss, int64_t df) {
  AnovaRow row;
  row.ss = ss;
  row.df = df;
  row.ms = ss / static_cast<double>(df);
  row.f = kNaN;
  row.p = kNaN;
  return row;
}

void Test(AnovaRow* row, const AnovaRow& denominator) {
  if (!(denominator.ms > 0)) return;
  row->f = row->ms / denominator.ms;
  row->p = FUpperTail(row->f, static_cast<double>(row->df), static_cast<double>(denominator.df));
}

nlohmann::json Number(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

nlohmann::json PointsJson(const Points& points) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < points.rows(); ++i) rows.push_back({points(i, 0), points(i, 1)});
  return rows;
}

}  // namespace

MirrorSuperimposition SuperimposeWithMirrors(const std::vector<SymmetryObservation>& observations,
                                             const std::vector<int>& mirror_partners) {
  CheckPartners(mirror_partners);
  const std::vector<std::vector<size_t>> slots = CheckDesign(observations, static_cast<int>(mirror_partners.size()));
  MirrorSuperimposition result;
  result.individuals = static_cast<int>(slots.size());
  result.replicates = static_cast<int>(slots.front().size());

  // shapes[2k] is observation slot k's original, shapes[2k + 1] its mirror copy.
  std::vector<Points> shapes;
  for (const std::vector<size_t>& replicates : slots) {
    for (size_t index : replicates) {
      const Points& c = observations[index].configuration;
      shapes.push_back(Normalised(c));
      shapes.push_back(Normalised(MirrorCopy(c, mirror_partners)));
    }
  }

  // Start from the first configuration made symmetric (its average with its mirror copy).
  Points consensus = Normalised(shapes[0] + AlignProcrustes(shapes[1], shapes[0]).aligned);
  std::vector<Points> aligned(shapes.size());
  for (int iteration = 1;; ++iteration) {
    if (iteration > kMaxIterations)
      Fail("the Procrustes superimposition did not converge in " + std::to_string(kMaxIterations) + " iterations");
    Points sum = Points::Zero(consensus.rows(), 2);
    for (size_t k = 0; k < shapes.size(); ++k) {
      aligned[k] = AlignProcrustes(shapes[k], consensus).aligned;
      sum += aligned[k];
    }
    const Points next = sum / sum.norm();
    const double change = (next - consensus).norm();
    consensus = next;
    result.iterations = iteration;
    if (change < kConsensusTolerance) break;
  }

  // Final fit onto the converged consensus, then the orthogonal projection into the tangent
  // space at the consensus (kept on the consensus: x - <x, c> c + c).
  result.consensus = consensus;
  result.originals.assign(slots.size(), {});
  result.mirror_copies.assign(slots.size(), {});
  size_t k = 0;
  for (size_t i = 0; i < slots.size(); ++i) {
    for (size_t j = 0; j < slots[i].size(); ++j, k += 2) {
      for (size_t s = 0; s < 2; ++s) {
        const Points fitted = AlignProcrustes(shapes[k + s], consensus).aligned;
        const double along = (fitted.array() * consensus.array()).sum();
        (s == 0 ? result.originals : result.mirror_copies)[i].push_back(fitted - along * consensus + consensus);
      }
    }
  }
  return result;
}

ObjectSymmetryAnova ProcrustesAnovaOfObjectSymmetry(const std::vector<SymmetryObservation>& observations,
                                                    const std::vector<int>& mirror_partners) {
  const PairCounts counts = CheckPartners(mirror_partners);
  const MirrorSuperimposition fit = SuperimposeWithMirrors(observations, mirror_partners);
  const int n = fit.individuals, r = fit.replicates;
  const Eigen::Index points = fit.consensus.rows();

  // Means of the cells (individual x side), individuals, sides and all.
  std::vector<std::array<Points, 2>> cell(static_cast<size_t>(n));
  std::array<Points, 2> side_mean = {Points::Zero(points, 2), Points::Zero(points, 2)};
  for (int i = 0; i < n; ++i) {
    for (int s = 0; s < 2; ++s) {
      Points sum = Points::Zero(points, 2);
      for (const Points& x : (s == 0 ? fit.originals : fit.mirror_copies)[static_cast<size_t>(i)]) sum += x;
      cell[static_cast<size_t>(i)][static_cast<size_t>(s)] = sum / r;
      side_mean[static_cast<size_t>(s)] += sum / (static_cast<double>(n) * r);
    }
  }
  const Points grand = (side_mean[0] + side_mean[1]) / 2;

  double ss_individual = 0, ss_side = 0, ss_interaction = 0, ss_error_sym = 0, ss_error_asym = 0;
  for (int s = 0; s < 2; ++s) ss_side += static_cast<double>(n) * r * (side_mean[static_cast<size_t>(s)] - grand).squaredNorm();
  for (int i = 0; i < n; ++i) {
    const std::array<Points, 2>& c = cell[static_cast<size_t>(i)];
    const Points individual_mean = (c[0] + c[1]) / 2;
    ss_individual += 2.0 * r * (individual_mean - grand).squaredNorm();
    for (int s = 0; s < 2; ++s)
      ss_interaction += r * (c[static_cast<size_t>(s)] - individual_mean - side_mean[static_cast<size_t>(s)] + grand).squaredNorm();
    for (int j = 0; j < r; ++j) {
      // |a + b|^2 + |a - b|^2 = 2|a|^2 + 2|b|^2 splits the two deviations of a replicate
      // (original and mirror copy) into their symmetric and asymmetric parts.
      const Points original = fit.originals[static_cast<size_t>(i)][static_cast<size_t>(j)] - c[0];
      const Points mirror = fit.mirror_copies[static_cast<size_t>(i)][static_cast<size_t>(j)] - c[1];
      ss_error_sym += (original + mirror).squaredNorm() / 2;
      ss_error_asym += (original - mirror).squaredNorm() / 2;
    }
  }

  ObjectSymmetryAnova a;
  a.individuals = n;
  a.replicates = r;
  a.landmarks = static_cast<int>(points);
  a.pairs = counts.pairs;
  a.midline = counts.midline;
  const int q = 2 * counts.pairs + counts.midline - 2;
  a.component_dimensions = q;
  a.individual = Row(ss_individual, int64_t{n - 1} * q);
  a.side = Row(ss_side, q);
  a.individual_by_side = Row(ss_interaction, int64_t{n - 1} * q);
  a.error = Row(ss_error_sym + ss_error_asym, int64_t{n} * (r - 1) * 2 * q);
  Test(&a.individual, a.individual_by_side);
  Test(&a.side, a.individual_by_side);
  Test(&a.individual_by_side, a.error);
  a.total_ss = ss_individual + ss_side + ss_interaction + a.error.ss;

  // The components of the header, from mean squares on observation counts.
  const double ms_individual = ss_individual / (n - 1);
  const double ms_interaction = ss_interaction / (n - 1);
  const double error_count = static_cast<double>(n) * (r - 1);
  SymmetryVarianceComponents& v = a.components;
  v.individual = (ms_individual - ss_error_sym / error_count) / (2.0 * r);
  v.directional_asymmetry = (ss_side - ms_interaction) / (2.0 * n * r);
  v.fluctuating_asymmetry = (ms_interaction - ss_error_asym / error_count) / (2.0 * r);
  v.measurement_error = a.error.ss / (2 * error_count);
  v.measurement_error_asymmetric = ss_error_asym / (2 * error_count);

  a.consensus = fit.consensus;
  a.directional_asymmetry = (side_mean[0] - side_mean[1]) / 2;
  a.iterations = fit.iterations;
  return a;
}

nlohmann::json ToJson(const ObjectSymmetryAnova& a) {
  nlohmann::json table = nlohmann::json::array();
  const std::pair<const char*, const AnovaRow*> rows[] = {
      {"individual", &a.individual}, {"side", &a.side}, {"individual_x_side", &a.individual_by_side}, {"error", &a.error}};
  for (const auto& [effect, row] : rows)
    table.push_back({{"effect", effect}, {"ss", row->ss}, {"df", row->df}, {"ms", Number(row->ms)}, {"f", Number(row->f)},
                     {"p", Number(row->p)}});
  const SymmetryVarianceComponents& v = a.components;
  return {{"method", "Procrustes ANOVA of object symmetry (Klingenberg, Barluenga & Meyer 2002), Goodall's F"},
          {"design", {{"individuals", a.individuals}, {"replicates", a.replicates}, {"landmarks", a.landmarks},
                      {"pairs", a.pairs}, {"midline", a.midline}, {"component_dimensions", a.component_dimensions}}},
          {"table", table},
          {"total_ss", a.total_ss},
          {"variance_components", {{"individual", v.individual}, {"directional_asymmetry", v.directional_asymmetry},
                                   {"fluctuating_asymmetry", v.fluctuating_asymmetry},
                                   {"measurement_error", v.measurement_error},
                                   {"measurement_error_asymmetric", v.measurement_error_asymmetric}}},
          {"consensus", PointsJson(a.consensus)},
          {"directional_asymmetry", PointsJson(a.directional_asymmetry)},
          {"iterations", a.iterations}};
}

}  // namespace hemiface

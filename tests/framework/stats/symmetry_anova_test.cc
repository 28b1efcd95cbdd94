#include "framework/stats/symmetry_anova.h"

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <random>

#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

using namespace hemiface;

namespace {

bool Near(double value, double expected, double relative) {
  return std::fabs(value - expected) <= relative * std::fabs(expected);
}

// x -> -x with every point relabelled to its partner: the operation the analysis undoes.
Points Mirrored(const Points& points, const std::vector<int>& partners) {
  Points out(points.rows(), 2);
  for (Eigen::Index i = 0; i < points.rows(); ++i) out.row(partners[static_cast<size_t>(i)]) << -points(i, 0), points(i, 1);
  return out;
}

Points Similarity(const Points& p, double angle, double scale, double tx, double ty) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return ((scale * p * r.transpose()).rowwise() + Eigen::RowVector2d(tx, ty));
}

Points Gaussian(Eigen::Index rows, double sd, std::mt19937* random) {
  std::normal_distribution<double> normal(0.0, sd);
  Points p(rows, 2);
  for (Eigen::Index i = 0; i < rows; ++i) p.row(i) << normal(*random), normal(*random);
  return p;
}

// ---- The 5-point example of tests/scripts/symmetry_anova_reference.py ----

const std::vector<int> kFivePartners = {1, 0, 3, 2, 4};

std::vector<SymmetryObservation> FivePointExample() {
  const double data[3][2][5][2] = {
      {{{-1.00, 0.10}, {1.05, 0.00}, {-0.62, 1.02}, {0.60, 0.97}, {0.03, -1.00}},
       {{-1.02, 0.12}, {1.04, 0.01}, {-0.60, 1.00}, {0.61, 0.99}, {0.02, -1.01}}},
      {{{-0.90, -0.05}, {0.95, 0.02}, {-0.70, 1.10}, {0.66, 1.12}, {-0.04, -0.93}},
       {{-0.92, -0.04}, {0.93, 0.00}, {-0.69, 1.09}, {0.68, 1.10}, {-0.05, -0.95}}},
      {{{-1.10, 0.00}, {1.08, 0.06}, {-0.55, 0.90}, {0.58, 0.88}, {0.00, -1.08}},
       {{-1.09, 0.02}, {1.10, 0.05}, {-0.56, 0.92}, {0.57, 0.90}, {0.01, -1.06}}}};
  std::vector<SymmetryObservation> observations;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) {
      SymmetryObservation o;
      o.individual = i;
      o.replicate = j;
      o.configuration.resize(5, 2);
      for (int k = 0; k < 5; ++k) o.configuration.row(k) << data[i][j][k][0], data[i][j][k][1];
      observations.push_back(o);
    }
  }
  return observations;
}

// ---- A synthetic study on the iBUG 68 markup with known components ----

struct StudySettings {
  int individuals = 100;
  int replicates = 6;
  double individual_sd = 0.010;  // symmetric variation between individuals, per coordinate
  double da_sd = 0.012;          // the fixed directional asymmetry is drawn once with this sd
  double fa_sd = 0.004;          // individual asymmetry, per coordinate
  double error_sd = 0.004;       // replicate (frame) noise, per coordinate
  bool symmetric_only = false;   // no DA, FA, and symmetric replicate noise
  unsigned seed = 1;
};

// The true components in the units of the analysis (squared Procrustes distance at unit
// centroid size), to first order in the variation: a variance sd^2 per coordinate spans the q
// dimensions of its component (2q for the error) once the Procrustes fit has removed the
// similarity directions (x shift and rotation are asymmetric, y shift and scale symmetric), and
// scales by 1 / (centroid size of the mean face)^2; the fixed DA is projected exactly.
struct StudyTruth {
  double individual = 0, directional_asymmetry = 0, fluctuating_asymmetry = 0, measurement_error = 0;
};

std::vector<SymmetryObservation> SimulateStudy(const StudySettings& settings, StudyTruth* truth) {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const std::vector<int> partners = scheme.MirrorPartners();
  const Points base = Centred((scheme.reference_shape + Mirrored(scheme.reference_shape, partners)) / 2);
  const double size = base.norm();
  const int q = 66;
  std::mt19937 random(settings.seed);
  auto symmetric = [&](double sd) {
    const Points g = Gaussian(68, sd, &random);
    return Points((g + Mirrored(g, partners)) / 2);
  };
  auto asymmetric = [&](double sd) {
    const Points g = Gaussian(68, sd, &random);
    return Points((g - Mirrored(g, partners)) / 2);
  };
  const Points da = settings.symmetric_only ? Points::Zero(68, 2) : asymmetric(settings.da_sd);

  // Tangent space at the mean face: remove its shifts, rotation and scale (orthogonal).
  Points shift_x = Points::Zero(68, 2), shift_y = Points::Zero(68, 2), turn(68, 2);
  shift_x.col(0).setOnes();
  shift_y.col(1).setOnes();
  turn.col(0) = -base.col(1);
  turn.col(1) = base.col(0);
  Points da_tangent = da;
  for (const Points& direction : {shift_x, shift_y, turn, base}) {
    const Points unit = direction / direction.norm();
    da_tangent -= (da_tangent.array() * unit.array()).sum() * unit;
  }
  truth->individual = q * settings.individual_sd * settings.individual_sd / (size * size);
  truth->directional_asymmetry = da_tangent.squaredNorm() / (size * size);
  truth->fluctuating_asymmetry = settings.symmetric_only ? 0 : q * settings.fa_sd * settings.fa_sd / (size * size);
  truth->measurement_error = 2 * q * settings.error_sd * settings.error_sd / (size * size);

  std::uniform_real_distribution<double> angle(-0.3, 0.3), scale(80, 200), shift(0, 500);
  std::vector<SymmetryObservation> observations;
  for (int i = 0; i < settings.individuals; ++i) {
    const Points individual = symmetric(settings.individual_sd);
    const Points fa = settings.symmetric_only ? Points::Zero(68, 2) : asymmetric(settings.fa_sd);
    for (int j = 0; j < settings.replicates; ++j) {
      const Points noise = settings.symmetric_only ? symmetric(settings.error_sd) : Gaussian(68, settings.error_sd, &random);
      SymmetryObservation o;
      o.individual = i;
      o.replicate = j;
      o.configuration = Similarity(base + individual + da + fa + noise, angle(random), scale(random), shift(random), shift(random));
      observations.push_back(o);
    }
  }
  return observations;
}

std::string MessageOf(const std::function<void()>& run) {
  try {
    run();
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kData);
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("a small example matches an independent implementation (tests/scripts/symmetry_anova_reference.py)") {
  const ObjectSymmetryAnova a = ProcrustesAnovaOfObjectSymmetry(FivePointExample(), kFivePartners);
  CHECK(a.pairs == 2);
  CHECK(a.midline == 1);
  CHECK(a.component_dimensions == 3);  // 2 * 2 + 1 - 2
  CHECK(Near(a.individual.ss, 0.055233925079299917, 1e-10));
  CHECK(Near(a.side.ss, 0.00053388176453997912, 1e-10));
  CHECK(Near(a.individual_by_side.ss, 0.0068247865572906314, 1e-10));
  CHECK(Near(a.error.ss, 0.00079313153425201457, 1e-10));
  CHECK(Near(a.total_ss, 0.063385724935382526, 1e-10));
  CHECK(a.individual.df == 6);
  CHECK(a.side.df == 3);
  CHECK(a.individual_by_side.df == 6);
  CHECK(a.error.df == 18);
  CHECK(Near(a.individual.f, 8.0931358974583372, 1e-10));
  CHECK(Near(a.individual.p, 0.011202736785924304, 1e-9));
  CHECK(Near(a.side.f, 0.15645376161094907, 1e-10));
  CHECK(Near(a.side.p, 0.92175436916734499, 1e-9));
  CHECK(Near(a.individual_by_side.f, 25.814582812144554, 1e-10));
  CHECK(Near(a.individual_by_side.p, 6.4942852480555401e-08, 1e-8));
  CHECK(std::isnan(a.error.f));
  CHECK(Near(a.components.individual, 0.0068884139933400442, 1e-9));
  CHECK(Near(a.components.directional_asymmetry, -0.00023987595950877806, 1e-9));  // not truncated at 0
  CHECK(Near(a.components.fluctuating_asymmetry, 0.00080283066671277335, 1e-9));
  CHECK(Near(a.components.measurement_error, 0.00013218858904200242, 1e-9));
  CHECK(Near(a.components.measurement_error_asymmetric, 0.00060321183538266678 / 6, 1e-9));
  // The consensus is symmetric: its mirror image fits it exactly by a proper rotation.
  CHECK(AlignProcrustes(Mirrored(a.consensus, kFivePartners), a.consensus).rms < 1e-12);
  CHECK(a.consensus.norm() == doctest::Approx(1.0));

  const nlohmann::json j = ToJson(a);
  CHECK(j["table"][2]["effect"] == "individual_x_side");
  CHECK(j["table"][2]["df"] == 6);
  CHECK(j["table"][3]["f"].is_null());
  CHECK(j["design"]["component_dimensions"] == 3);
  CHECK(j["variance_components"]["fluctuating_asymmetry"].get<double>() == a.components.fluctuating_asymmetry);
  CHECK(j["consensus"].size() == 5);
}

TEST_CASE("the sums of squares are those of explicit loops over cells, points and coordinates") {
  StudySettings settings;
  settings.individuals = 5;
  settings.replicates = 3;
  StudyTruth truth;
  const std::vector<SymmetryObservation> observations = SimulateStudy(settings, &truth);
  const std::vector<int> partners = LandmarkScheme::IBug68().MirrorPartners();
  const MirrorSuperimposition fit = SuperimposeWithMirrors(observations, partners);
  const ObjectSymmetryAnova a = ProcrustesAnovaOfObjectSymmetry(observations, partners);
  REQUIRE(fit.individuals == 5);
  REQUIRE(fit.replicates == 3);
  const int n = 5, r = 3;
  auto x = [&](int i, int s, int j, int point, int coordinate) {
    return (s == 0 ? fit.originals : fit.mirror_copies)[i][j](point, coordinate);
  };
  double ss_individual = 0, ss_side = 0, ss_interaction = 0, ss_error = 0, ss_total = 0;
  for (int point = 0; point < 68; ++point) {
    for (int coordinate = 0; coordinate < 2; ++coordinate) {
      double grand = 0, individual[5] = {}, side[2] = {}, cell[5][2] = {};
      for (int i = 0; i < n; ++i)
        for (int s = 0; s < 2; ++s)
          for (int j = 0; j < r; ++j) {
            const double v = x(i, s, j, point, coordinate);
            grand += v / (2 * n * r);
            individual[i] += v / (2 * r);
            side[s] += v / (n * r);
            cell[i][s] += v / r;
          }
      for (int i = 0; i < n; ++i)
        for (int s = 0; s < 2; ++s)
          for (int j = 0; j < r; ++j) {
            const double v = x(i, s, j, point, coordinate);
            ss_individual += std::pow(individual[i] - grand, 2);
            ss_side += std::pow(side[s] - grand, 2);
            ss_interaction += std::pow(cell[i][s] - individual[i] - side[s] + grand, 2);
            ss_error += std::pow(v - cell[i][s], 2);
            ss_total += std::pow(v - grand, 2);
          }
    }
  }
  CHECK(Near(a.individual.ss, ss_individual, 1e-10));
  CHECK(Near(a.side.ss, ss_side, 1e-10));
  CHECK(Near(a.individual_by_side.ss, ss_interaction, 1e-10));
  CHECK(Near(a.error.ss, ss_error, 1e-10));
  CHECK(Near(a.total_ss, ss_total, 1e-10));
  CHECK(a.component_dimensions == 66);  // iBUG 68: 29 pairs, 10 midline points
  CHECK(a.individual.df == 4 * 66);
  CHECK(a.error.df == 5 * 2 * 132);
  // The mirror copy of every replicate is the reflection of its original in the symmetric
  // consensus' frame: reflecting and relabelling it once more gives the original back.
  const Eigen::Matrix2d axis = AlignProcrustes(Mirrored(fit.consensus, partners), fit.consensus).rotation;
  const Points back = Mirrored(fit.mirror_copies[2][1], partners) * axis.transpose();
  CHECK((back - fit.originals[2][1]).norm() < 1e-12);
}

TEST_CASE("the degrees of freedom are the dimensions each effect spans") {
  // 5 points, 2 pairs and 1 midline point: q = 3. With more individuals than dimensions the
  // individual and individual x side effects each span q dimensions, the error 2q.
  std::mt19937 random(7);
  const Points base = (Points(5, 2) << -1, 0, 1, 0, -0.6, 1, 0.6, 1, 0, -1).finished();
  std::vector<SymmetryObservation> observations;
  for (int i = 0; i < 12; ++i) {
    const Points individual = Gaussian(5, 0.05, &random);
    for (int j = 0; j < 3; ++j) observations.push_back({i, j, base + individual + Gaussian(5, 0.01, &random)});
  }
  const MirrorSuperimposition fit = SuperimposeWithMirrors(observations, kFivePartners);
  auto row = [](const Points& p) { return Eigen::Map<const Eigen::RowVectorXd>(p.data(), p.size()); };
  Eigen::MatrixXd individual(12, 10), interaction(12, 10), error(36, 10);
  Points grand = Points::Zero(5, 2);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 3; ++j) grand += (fit.originals[i][j] + fit.mirror_copies[i][j]) / 72.0;
  for (int i = 0; i < 12; ++i) {
    Points cell_original = Points::Zero(5, 2), cell_mirror = Points::Zero(5, 2);
    for (int j = 0; j < 3; ++j) {
      cell_original += fit.originals[i][j] / 3.0;
      cell_mirror += fit.mirror_copies[i][j] / 3.0;
    }
    individual.row(i) = row(Points((cell_original + cell_mirror) / 2 - grand));
    interaction.row(i) = row(Points((cell_original - cell_mirror) / 2));
    for (int j = 0; j < 3; ++j) error.row(3 * i + j) = row(Points(fit.originals[i][j] - cell_original));
  }
  // Interaction effects are the individual asymmetries about their mean.
  interaction.rowwise() -= interaction.colwise().mean();
  // Rank from the eigenvalues of m^T m (squared singular values): the effects' dimensions
  // have eigenvalues above 1e-4, the others are rounding noise below 1e-17.
  auto rank = [](const Eigen::MatrixXd& m) {
    const Eigen::VectorXd eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m.transpose() * m).eigenvalues();
    return (eigenvalues.array() > 1e-10 * eigenvalues.maxCoeff()).count();
  };
  CHECK(rank(individual) == 3);
  CHECK(rank(interaction) == 3);
  CHECK(rank(error) == 6);
  const ObjectSymmetryAnova a = ProcrustesAnovaOfObjectSymmetry(observations, kFivePartners);
  CHECK(a.individual.df == 11 * 3);
  CHECK(a.side.df == 3);
  CHECK(a.individual_by_side.df == 11 * 3);
  CHECK(a.error.df == 12 * 2 * 6);
}

TEST_CASE("a mirror-symmetric study has no side, individual x side or asymmetric error variation") {
  StudySettings settings;
  settings.individuals = 6;
  settings.replicates = 3;
  settings.symmetric_only = true;
  StudyTruth truth;
  const ObjectSymmetryAnova a =
      ProcrustesAnovaOfObjectSymmetry(SimulateStudy(settings, &truth), LandmarkScheme::IBug68().MirrorPartners());
  MESSAGE("SS individual " << a.individual.ss << ", side " << a.side.ss << ", ind x side " << a.individual_by_side.ss
                           << ", error " << a.error.ss << " of which asymmetric "
                           << a.components.measurement_error_asymmetric * 2 * 12);
  CHECK(a.individual.ss > 1e-4);
  CHECK(a.error.ss > 1e-5);
  CHECK(a.side.ss < 1e-24);
  CHECK(a.individual_by_side.ss < 1e-24);
  CHECK(a.components.measurement_error_asymmetric < 1e-24);
  CHECK(std::fabs(a.components.fluctuating_asymmetry) < 1e-24);
  CHECK(std::fabs(a.components.directional_asymmetry) < 1e-24);
  CHECK(a.directional_asymmetry.norm() < 1e-12);
}

TEST_CASE("position, size and rotation of each configuration, and the order of the observations, change nothing") {
  StudySettings settings;
  settings.individuals = 6;
  settings.replicates = 3;
  StudyTruth truth;
  const std::vector<SymmetryObservation> observations = SimulateStudy(settings, &truth);
  const std::vector<int> partners = LandmarkScheme::IBug68().MirrorPartners();
  std::vector<SymmetryObservation> moved = observations;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> angle(-3, 3), scale(0.01, 100), shift(-1e3, 1e3);
  for (SymmetryObservation& o : moved) o.configuration = Similarity(o.configuration, angle(random), scale(random), shift(random), shift(random));
  std::shuffle(moved.begin(), moved.end(), random);
  const ObjectSymmetryAnova a = ProcrustesAnovaOfObjectSymmetry(observations, partners);
  const ObjectSymmetryAnova b = ProcrustesAnovaOfObjectSymmetry(moved, partners);
  CHECK(Near(b.individual.ss, a.individual.ss, 1e-9));
  CHECK(Near(b.side.ss, a.side.ss, 1e-9));
  CHECK(Near(b.individual_by_side.ss, a.individual_by_side.ss, 1e-9));
  CHECK(Near(b.error.ss, a.error.ss, 1e-9));
  CHECK(Near(b.components.fluctuating_asymmetry, a.components.fluctuating_asymmetry, 1e-9));
  CHECK(Near(b.components.directional_asymmetry, a.components.directional_asymmetry, 1e-9));
  CHECK(Near(b.individual_by_side.p, a.individual_by_side.p, 1e-9));
}

TEST_CASE("synthetic study: the known DA and FA variances are recovered within 10%") {
  // 100 individuals x 6 replicates. Over seeds 1-50 (run when this test was written) the
  // estimate / truth ratios were DA 0.981-1.012 (sd 0.007), FA 0.951-1.063 (sd 0.023),
  // individual 0.950-1.033 (sd 0.018), means within 0.5% of 1: 10% is more than 4 sd of the
  // worst. The test keeps seed 1 (DA 0.985, FA 0.997).
  StudySettings settings;
  StudyTruth truth;
  const ObjectSymmetryAnova a =
      ProcrustesAnovaOfObjectSymmetry(SimulateStudy(settings, &truth), LandmarkScheme::IBug68().MirrorPartners());
  const SymmetryVarianceComponents& v = a.components;
  MESSAGE("DA true " << truth.directional_asymmetry << " estimated " << v.directional_asymmetry);
  MESSAGE("FA true " << truth.fluctuating_asymmetry << " estimated " << v.fluctuating_asymmetry);
  MESSAGE("individual true " << truth.individual << " estimated " << v.individual);
  MESSAGE("error true " << truth.measurement_error << " estimated " << v.measurement_error);
  CHECK(Near(v.directional_asymmetry, truth.directional_asymmetry, 0.10));
  CHECK(Near(v.fluctuating_asymmetry, truth.fluctuating_asymmetry, 0.10));
  CHECK(Near(v.individual, truth.individual, 0.10));
  CHECK(Near(v.measurement_error, truth.measurement_error, 0.10));
  CHECK(Near(v.measurement_error_asymmetric, truth.measurement_error / 2, 0.10));
  // All three effects are there, and the tests find them.
  CHECK(a.individual.p < 1e-6);
  CHECK(a.side.p < 1e-6);
  CHECK(a.individual_by_side.p < 1e-6);
}

TEST_CASE("bad designs and tables are named") {
  const std::vector<SymmetryObservation> good = FivePointExample();
  auto run = [](std::vector<SymmetryObservation> observations, std::vector<int> partners = kFivePartners) {
    return MessageOf([&] { ProcrustesAnovaOfObjectSymmetry(observations, partners); });
  };
  CHECK(run({}) == "symmetry ANOVA: no observations");

  std::vector<SymmetryObservation> unbalanced = good;
  unbalanced.pop_back();  // individual 2 keeps only replicate 0
  CHECK(run(unbalanced) ==
        "symmetry ANOVA: unbalanced design: individual 0 has 2 replicates, individual 2 has 1; every individual needs the same number");

  std::vector<SymmetryObservation> single;
  for (const SymmetryObservation& o : good)
    if (o.replicate == 0) single.push_back(o);
  CHECK(run(single) == "symmetry ANOVA: need at least 2 replicates per individual (the error term), got 1");

  std::vector<SymmetryObservation> one_individual(good.begin(), good.begin() + 2);
  CHECK(run(one_individual) == "symmetry ANOVA: need at least 2 individuals, got 1");

  std::vector<SymmetryObservation> repeated = good;
  repeated[1].replicate = 0;
  CHECK(run(repeated) == "symmetry ANOVA: individual 0 has replicate 0 twice");

  std::vector<SymmetryObservation> gap = good;
  for (SymmetryObservation& o : gap)
    if (o.individual == 2) o.individual = 3;
  CHECK(run(gap) == "symmetry ANOVA: individual 2 has no observations (individuals must be 0..3)");

  std::vector<SymmetryObservation> skipped = good;
  skipped[1].replicate = 2;
  CHECK(run(skipped) == "symmetry ANOVA: individual 0 has no replicate 1 (replicates must be 0..2)");

  std::vector<SymmetryObservation> short_one = good;
  short_one[3].configuration.conservativeResize(4, 2);
  CHECK(run(short_one) == "symmetry ANOVA: observation 3 (individual 1, replicate 1) has 4 points; the mirror partner table has 5");

  std::vector<SymmetryObservation> not_finite = good;
  not_finite[4].configuration(2, 1) = NAN;
  CHECK(run(not_finite) == "symmetry ANOVA: observation 4 (individual 2, replicate 0) has a non-finite coordinate");

  std::vector<SymmetryObservation> collapsed = good;
  collapsed[5].configuration.setConstant(3.0);
  CHECK(run(collapsed) == "symmetry ANOVA: observation 5 (individual 2, replicate 1) has all points equal (no shape)");

  CHECK(run(good, {1, 0, 3, 2, -1}) ==
        "symmetry ANOVA: point 4 has no mirror partner in 0..4 (midline points are their own partner)");
  CHECK(run(good, {1, 2, 3, 2, 4}) == "symmetry ANOVA: mirror partners are not a pairing: point 0 -> 1 but point 1 -> 2");
  CHECK(run(good, {0, 1}) == "symmetry ANOVA: need at least 3 landmarks, the mirror partner table has 2");
}

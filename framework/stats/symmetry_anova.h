#pragma once
// Procrustes ANOVA of object symmetry (Klingenberg, Barluenga & Meyer 2002, Evolution
// 56:1909-1920), as MorphoJ and geomorph's bilat.symmetry(object.sym = TRUE) compute it: a
// face is one object whose left and right halves are mirror images, so its asymmetry is the
// difference between the face and its own mirror image.
//
// Method (the steps of geomorph's bilat.symmetry and gpagen):
//  1. Every configuration gets a mirror copy: x -> -x, then each point swaps label with its
//     mirror partner (midline points keep theirs).
//  2. One generalised Procrustes superimposition of all originals and mirror copies together:
//     centred, scaled to unit centroid size, turned (proper rotation, det = +1) onto the
//     consensus, which is re-estimated until it stops moving (a partial Procrustes fit), then
//     orthogonally projected into the tangent space at the consensus (geomorph's orp).
//     Because the sample holds every mirror image, the consensus is symmetric.
//  3. A two-factor ANOVA of the Procrustes coordinates, sums of squares summed over all
//     coordinates: individual (random), side (fixed: original or mirror copy), individual x
//     side and error (the replicates: frames or sessions of one individual).
//
// Degrees of freedom, for p landmarks in 2-D of which m lie on the midline (pairs = (p - m) / 2):
// the symmetric and the asymmetric parts of shape space both have q = 2 * pairs + m - 2
// dimensions. (A symmetric configuration has 2 coordinates per pair and 1 per midline point,
// less scale and shift along the midline; the 2p - 4 dimensions of shape space leave q more
// for asymmetry.) Individual variation is symmetric; side and individual x side are
// asymmetric; the error has both. Goodall's F counts each effect's observation degrees of
// freedom times the dimensions it spans (Goodall 1991; Klingenberg & McIntyre 1998), here:
//   individual         (n - 1) q        side   q
//   individual x side  (n - 1) q        error  n (r - 1) 2q
// for n individuals with r replicates each. These counts are derived as above and checked as
// ranks of the effects in the tests (the paper's table was not at hand). They are the
// observation counts geomorph reports (n - 1, 1, n - 1, 2n (r - 1)) times q, so the F ratios
// are the same either way; only the p-values use Goodall's counts, which assume isotropic
// variation. The tests are those of Klingenberg et al. and bilat.symmetry: individual and side
// over individual x side, individual x side over error.
//
// The design must be balanced (every individual the same number of replicates, at least 2), so
// type I and type III sums of squares agree.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

struct SymmetryObservation {
  int individual = -1;  // 0 .. n-1: the subject
  int replicate = -1;   // 0 .. r-1 within the individual: a frame or a session
  Points configuration;  // any position, size and rotation
};

// All originals and mirror copies in one superimposition, by individual and replicate: fitted
// at unit centroid size, then projected into the tangent space at the consensus.
struct MirrorSuperimposition {
  int individuals = 0;
  int replicates = 0;
  Points consensus;                               // symmetric, centred, unit centroid size
  std::vector<std::vector<Points>> originals;     // [individual][replicate]
  std::vector<std::vector<Points>> mirror_copies; // [individual][replicate], relabelled
  int iterations = 0;                             // of the consensus re-estimation
};

// Steps 1 and 2 above. `mirror_partners[i]` is the mirror partner of point i (itself on the
// midline), e.g. LandmarkScheme::MirrorPartners(). Throws Error(kData) naming the problem for
// an unbalanced or too small design (fewer than 2 individuals or 2 replicates, a missing or
// repeated individual/replicate index), a partner table that is not a pairing of the points,
// a configuration with the wrong point count, non-finite or all-equal points.
MirrorSuperimposition SuperimposeWithMirrors(const std::vector<SymmetryObservation>& observations,
                                             const std::vector<int>& mirror_partners);

struct AnovaRow {
  double ss = 0;       // sum of squares over all Procrustes coordinates
  int64_t df = 0;      // Goodall's degrees of freedom (see above)
  double ms = 0;       // ss / df
  double f = 0;        // NaN for the error row, and when the denominator is 0
  double p = 0;        // P(F >= f) on Goodall's df; NaN where f is
};

// Variance components from the expected mean squares, in squared Procrustes distance (summed
// over the coordinates of one configuration at unit centroid size). With the model
//   original  = mean + s_i + d + f_i + e_ij,   mirror copy = M(original),
// where M reflects and relabels, s_i (symmetric) is individual i's shape, d (asymmetric) the
// directional asymmetry, f_i (asymmetric, mean 0) individual i's fluctuating asymmetry and
// e_ij the error of replicate j; with MS_x = SS_x / (observation df: n - 1, 1, n - 1) and the
// error split by the parallelogram law into its symmetric and asymmetric parts
// (SS_error = SS_error_sym + SS_error_asym):
//   fluctuating_asymmetry  E|f_i|^2 = (MS_ind_x_side - SS_error_asym / (n (r - 1))) / (2r)
//   directional_asymmetry  |d|^2    = (MS_side - MS_ind_x_side) / (2 n r)
//   individual             E|s_i|^2 = (MS_ind - SS_error_sym / (n (r - 1))) / (2r)
//   measurement_error      E|e_ij|^2 = SS_error / (2 n (r - 1)),  of which asymmetric
//                          SS_error_asym / (2 n (r - 1))
// Each effect enters the table twice, in the original and (reflected) in the mirror copy,
// hence the 2s. Subtracting only the error of the same (asymmetric or symmetric) part keeps
// the components unbiased when the error is not isotropic; with isotropic error the FA
// component is half the classic (MS_ind_x_side - MS_error) / r of these mean squares (the
// restricted mixed model's interaction variance is 2 Var(f) for two sides). Estimates are not
// truncated at 0: a negative one says the component is below what the error can resolve.
struct SymmetryVarianceComponents {
  double individual = 0;
  double directional_asymmetry = 0;
  double fluctuating_asymmetry = 0;
  double measurement_error = 0;
  double measurement_error_asymmetric = 0;
};

struct ObjectSymmetryAnova {
  int individuals = 0;
  int replicates = 0;
  int landmarks = 0;
  int pairs = 0;
  int midline = 0;
  int component_dimensions = 0;  // q = 2 * pairs + midline - 2
  AnovaRow individual, side, individual_by_side, error;
  double total_ss = 0;
  SymmetryVarianceComponents components;
  Points consensus;              // the symmetric mean shape, unit centroid size
  Points directional_asymmetry;  // d: mean original minus mean mirror copy, halved, per point
  int iterations = 0;
};

// The whole analysis; throws as SuperimposeWithMirrors. Thread safe (pure function).
ObjectSymmetryAnova ProcrustesAnovaOfObjectSymmetry(const std::vector<SymmetryObservation>& observations,
                                                    const std::vector<int>& mirror_partners);

// {"design": {...}, "table": [{"effect", "ss", "df", "ms", "f", "p"}, ...], "total_ss",
//  "variance_components": {...}, "consensus": [[x, y], ...], "directional_asymmetry": [...]};
// undefined numbers are null.
nlohmann::json ToJson(const ObjectSymmetryAnova& anova);

}  // namespace hemiface

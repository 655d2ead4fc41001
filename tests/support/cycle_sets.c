/* tests/support/cycle_sets.c: the random parameter sets of the
 * return-map, continuation, event and piecewise tests, as one table: each
 * row a set drawn where a bug showed, named after the test that tells its
 * story (the comment above that test says what the set exercises), the
 * fields in the order of FIELDS below, each exactly as first printed
 * (%.17g).  The four sets used by several tests, with their stories:
 *   dip: a slip whose theta_dot dips towards 0 inside it as kappa_i falls;
 *   shoulder (static rule): a stick whose maxima of u come up to W S_f
 *     before its release as kappa_i changes (from 49.23);
 *   tangent_release (static rule): a release that turns tangent as
 *     Omega_0 falls (from 0.0669);
 *   stick_49: a branch in k (3 folds, then multipliers up to 62) whose
 *     corrector stalled, unnamed, at k = 824.12027: a maximum of u comes
 *     up to W S_f 0.17 s before the release of a 61.5 s stick, within the
 *     last interval of the 274 samples the monitor took (the monitor now
 *     locates every extremum of u). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cycle_sets.h"

/* the parameters each row sets, in order (the rest: Table 2's) */
static const char *const FIELDS[10] = {"J_T", "J_B", "k", "W", "Omega_0",
                                       "kappa_p", "kappa_i", "beta_v",
                                       "C_f", "S_f"};

static const struct {
    const char *name;
    double v[10];
} SETS[] = {
    /* test_continuation.c:interior_grazing_ends_the_branch */
    {"interior_grazing_ends_the_branch",
     {886.18890542184795, 253.79156510920876, 962.08999416551808,
      115373.75764275556, 1.8171697385108156, 24.340079057803798,
      44.712792267556281, 1.2823723012809445, 0.042520126022352674,
      0.0824187581192488}},
    /* test_continuation.c:kink_is_crossed */
    {"kink_is_crossed",
     {199.09074394920717, 1952.8403047979937, 68.96758571899079,
      44652.800939725967, 2.4355216346580359, 1320.751618550036,
      561.74984014172333, 256.61102102163613, 0.022107381542520281,
      0.12064813565059318}},
    /* test_continuation.c:slip_end_at_the_rule_limit */
    {"slip_end_at_the_rule_limit",
     {36.614273992275351, 21.12257415005811, 536.4061797188732,
      635.76552789285165, 0.25121231258541116, 6.2973115993534581,
      4.2274212831807301, 422.81162521429991, 0.097603480795570921,
      0.97853737276011321}},
    /* test_continuation.c:grazings_at_a_phase_end */
    {"grazings_at_a_phase_end",
     {677.37008763744643, 172.35462452136696, 1025.125366611544,
      43027.140866852322, 9.8067063547848843, 8.9686628109062774,
      939.79582892276437, 93.277590547517363, 0.028285459182025088,
      0.2478207165815918}},
    /* test_continuation.c:no_silent_jump_over_a_grazing */
    {"no_silent_jump_over_a_grazing",
     {95.502228166612568, 2.4791718436804877, 2643.0673217606791,
      8918.4199921531672, 0.061146439695951377, 10.259830986055654,
      56073.138117184229, 0.22491964267720885, 0.015173930895033065,
      0.10373715271467858}},
    /* test_continuation.c:no_silent_jump_over_a_grazing */
    {"no_silent_jump_over_a_grazing_2",
     {20620.026460361863, 9872.2952146193747, 7796.4214859019085,
      228652.64756409684, 0.35568774145439203, 96.646478760212418,
      1020.618002339187, 0.99792059744996164, 0.0070082171355031206,
      0.013411061603416241}},
    /* test_continuation.c:no_creep_at_a_tangent_slip_end */
    {"no_creep_at_a_tangent_slip_end",
     {1174.5438177847041, 98.660819685802238, 236.19774440978742,
      51979.275308073535, 3.5450398370667862, 43.059622246939469,
      2411.07331132538, 0, 0.011415568913130376, 0.10070216691042658}},
    /* test_continuation.c:no_creep_at_a_tangent_slip_end */
    {"no_creep_at_a_tangent_slip_end_2",
     {93.046583674553844, 505.1982963533049, 565.42461843750732,
      190111.35442011163, 10.076727273413715, 5.7279619475344354,
      112.15750316564318, 18.097214114343249, 0.010554541852130936,
      0.060567213656504866}},
    /* test_continuation.c:no_false_end_of_the_cycle */
    {"no_false_end_of_the_cycle",
     {1519.8917301348672, 93.076845307980207, 1114.9276452377565,
      72835.452572967872, 7.8003543680633571, 97.226926052462915,
      789.6326469559931, 0, 0.068870648791754932, 0.17401166488035888}},
    /* test_returnmap.c:period_two_is_named */
    {"period_two_is_named",
     {1041.905708124528, 128.59697837083931, 131.93427650732798,
      173681.0781265476, 9.7959353901493067, 361.02991692961206,
      49.916036174802421, 19.190635287076827, 0.0088727112955554969,
      0.079023687063171172}},
    /* test_piecewise.c:shallow_dip_mid_run,
     * test_ref_discontinuous.c:test_hidden_dip_exact */
    {"shallow_dip_mid_run",
     {1453.6409537691939, 510.19277629815576, 591.73282075133716,
      28655.898944285927, 1.8851589093284888, 4502.1845963088535,
      12.700635983776225, 122.99409323129763, 0.011935815868327045,
      0.094706975013647096}},
    /* test_piecewise.c:weak_controller_lag */
    {"weak_controller_lag",
     {48904.467331686843, 3.7856956763863789, 61842.847046024253,
      9802.2548122075204, 49.288348938706335, 5.182401834598739,
      3.6577762029067356, 14.742704348398586, 0.003551145353714702,
      0.35330544181538148}},
    /* test_piecewise.c:slow_mode_long_slip */
    {"slow_mode_long_slip",
     {1169.7602967406583, 12.670166575679062, 42768.721080772128,
      10.493169482782037, 1.7611366593129589, 4.4912910519672042,
      0.52454557082349673, 2944.5785265547406, 0.010833983653116884,
      0.058030105116749296}},
    /* test_events.c:slow_rise_from_rest */
    {"slow_rise_from_rest",
     {3.2898014122249437, 75469.444954364415, 60.790595309493746,
      23.232673820675611, 64.987845432644406, 74505.427103266062,
      211.49688265723231, 3636.4785892778409, 0.00057058661911713678,
      0.031409388415134722}},
    /* test_events.c:long_nearly_undamped_slip */
    {"long_nearly_undamped_slip",
     {19482.755973156083, 3.6748394494859609, 7.9514816181648209,
      27.907285389738366, 32.107915721146178, 0.12223417435074541,
      663.14252156904024, 0, 0.068268007704171171, 0.16393576960764544}},
    /* fixture_dip_set */
    {"dip",
     {163.46086061400976, 753.9721240139711, 370.92121731268207,
      8008.2741270717006, 3.6463729459423542, 63.427158681256216,
      57.83317957746614, 13.391393246034438, 0.038222697112136127,
      0.28934113990261778}},
    /* fixture_shoulder_set */
    {"shoulder",
     {207.90288695461186, 97.780429418962882, 299.89110373476279,
      24230.702531681261, 2.2690371974822083, 16.86357515267694,
      49.231542540796532, 0, 0.016675781078572736, 0.14431083460596816}},
    /* fixture_tangent_release_set */
    {"tangent_release",
     {12254.732444617948, 300.43205156953616, 296.69996391012472,
      1333.6521092729006, 0.066899952201955798, 0.15429020263211152,
      512.58306227271203, 0, 0.083369879199912678, 0.30053328120950734}},
    /* fixture_stick_set_49 */
    {"stick_49",
     {267.90289034488063, 3306.1322684539646, 690.3251339533598,
      2556.443649331386, 1.4134022487695339, 10.340860073355717,
      8.4232880370504635, 1.5770953111155828, 0.075806635231689623,
      0.2330610308196458}},
};

void fixture_random_set(ss_params *p, const char *name)
{
    for (size_t i = 0; i < sizeof SETS / sizeof SETS[0]; i++)
        if (strcmp(SETS[i].name, name) == 0) {
            ss_params_default(p);
            for (int f = 0; f < 10; f++)
                if (ss_params_set(p, FIELDS[f], SETS[i].v[f], NULL) != SS_OK)
                    abort(); /* (a row the library refuses: the table's bug) */
            return;
        }
    fprintf(stderr, "fixture_random_set: no set '%s'\n", name);
    abort();
}

/* test_params.c: parameter defaults, named setter and validation. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"

static void defaults_are_table2(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    assert_true(p.J_B == 446 && p.k == 315 && p.W == 1e5);
    assert_true(p.Omega_0 == 13.09 && p.kappa_p == 750 && p.kappa_i == 50);
    assert_true(p.beta_v == 0 && p.C_f == 0.041 && p.S_f == 0.1);
    assert_true(fabs(p.beta - 1.0 / 27) < 1e-17 && p.A == 20 && p.B == 20);
    assert_true(p.J_T == SS_DEFAULT_J_T);
    assert_int_equal(ss_params_check(&p, NULL), SS_OK);
}

static void names_round_trip(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    for (int i = 0; i < SS_NPARAMS; i++) {
        const char *n = ss_param_name(i);
        assert_non_null(n);
        assert_int_equal(ss_param_index(n), i);
        assert_int_equal(ss_params_set(&p, n, 1.5 + i, NULL), SS_OK);
        double v;
        assert_int_equal(ss_params_get(&p, n, &v, NULL), SS_OK);
        assert_true(v == 1.5 + i);
    }
    assert_null(ss_param_name(SS_NPARAMS));
    assert_int_equal(ss_param_index("J_t"), -1);
}

static void refusals_name_the_input(void **state)
{
    (void)state;
    ss_params p;
    ss_error e;
    ss_params_default(&p);
    struct { const char *name, *text; } bad[] = {
        {"J_T", "-1"}, {"J_B", "0"}, {"k", "nan"}, {"W", "inf"},
        {"C_f", "0"}, {"S_f", "-0.1"}, {"beta_v", "-1e-9"},
        {"kappa_p", "-3"}, {"kappa_i", "-1"}, {"J_T", "12abc"},
        {"J_T", ""}, {"J_T", "1e309"}, {"Omega_0", "-1"}, {"nosuch", "1"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ss_params q = p;
        memset(&e, 0, sizeof e);
        assert_int_equal(ss_params_set_text(&q, bad[i].name, bad[i].text, &e),
                         SS_EINVAL);
        assert_non_null(strstr(e.message, bad[i].name));
        assert_memory_equal(&q, &p, sizeof p); /* unchanged */
    }
    assert_int_equal(ss_params_assign(&p, " kappa_p = 50 ", &e), SS_OK);
    assert_true(p.kappa_p == 50);
    assert_int_equal(ss_params_assign(&p, "kappa_p 50", &e), SS_EINVAL);
    p.S_f = 0.041;
    assert_int_equal(ss_params_check(&p, &e), SS_EINVAL);
    assert_non_null(strstr(e.message, "S_f"));
}

static void file_reader(void **state)
{
    (void)state;
    char path[] = "/tmp/ss_params_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "# a comment\n\nkappa_p = 50   # gain\n kappa_i=750\n");
    fclose(f);
    ss_params p;
    ss_error e;
    ss_params_default(&p);
    assert_int_equal(ss_params_read_file(&p, path, &e), SS_OK);
    assert_true(p.kappa_p == 50 && p.kappa_i == 750);
    f = fopen(path, "w");
    fprintf(f, "kappa_p = 10\nbogus = 3\n");
    fclose(f);
    assert_int_equal(ss_params_read_file(&p, path, &e), SS_EINVAL);
    assert_non_null(strstr(e.message, ":2:"));
    assert_non_null(strstr(e.message, "bogus"));
    assert_true(p.kappa_p == 50); /* all or nothing */
    unlink(path);
    assert_int_equal(ss_params_read_file(&p, path, &e), SS_EIO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(defaults_are_table2),
        cmocka_unit_test(names_round_trip),
        cmocka_unit_test(refusals_name_the_input),
        cmocka_unit_test(file_reader),
    };
    return cmocka_run_group_tests_name("params", tests, NULL, NULL);
}

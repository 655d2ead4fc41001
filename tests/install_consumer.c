/* install_consumer.c: a program built against an installed libstickslip
 * through pkg-config (tests/install.sh). */
#include <stdio.h>
#include <stickslip/stickslip.h>

int main(void)
{
    ss_params p;
    ss_error e;
    ss_params_default(&p);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    if (!pw)
        return 1;
    ss_event ev;
    int st = ss_piecewise_find_event(pw, 30, &ev, &e);
    printf("%s %s %.6f\n", ss_version(), ss_status_name(st), ev.t);
    ss_piecewise_free(pw);
    return st == SS_OK && ev.from == SS_STICK ? 0 : 1;
}

/* expm.c: the matrix exponential where the modal basis is not used: exp(M
 * s) of a 4x4 (the stick's and an off-modal slip's transition matrix) and
 * the slip state's change by Van Loan's block form, both by GSL's scaling
 * and squaring, or through the block-diagonal basis (slip_blocks.c). */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include "piecewise_impl.h"

int ss__expm(const double M[16], double s, double E[16])
{
    double as[16];
    for (int i = 0; i < 16; i++)
        as[i] = M[i] * s;
    gsl_matrix_view A = gsl_matrix_view_array(as, 4, 4);
    gsl_matrix_view R = gsl_matrix_view_array(E, 4, 4);
    int st = gsl_linalg_exponential_ss(&A.matrix, &R.matrix, GSL_PREC_DOUBLE);
    return st == GSL_SUCCESS ? SS_OK : SS_EGSL;
}

/* (e^{A s} - I) z0 = int_0^s e^{A r} f0 dr, f0 = A z0, as the last column
 * of exp([[A s, f0 s], [0, 0]]) (Van Loan's block form): it never forms
 * e^{A s} z0 - z0, which cancels where z0 = y0 - dstar is huge and the
 * change small (huge W: eps |dstar| in the state; tests/test_stiff.c). */
int ss__slip_expm_change(const slip_basis *b, double s, const double f0[4],
                         double dz[4])
{
    if (b->blocks) {
        ss__slip_blocks_change(b, s, f0, dz);
        return SS_OK;
    }
    return ss__slip_vanloan_change(b, s, f0, dz);
}

int ss__slip_vanloan_change(const slip_basis *b, double s, const double f0[4],
                            double dz[4])
{
    double m[25] = {0}, e[25];
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++)
            m[5 * i + j] = b->A[4 * i + j] * s;
        m[5 * i + 4] = f0[i] * s;
    }
    gsl_matrix_view M = gsl_matrix_view_array(m, 5, 5);
    gsl_matrix_view E = gsl_matrix_view_array(e, 5, 5);
    if (gsl_linalg_exponential_ss(&M.matrix, &E.matrix, GSL_PREC_DOUBLE)
        != GSL_SUCCESS)
        return SS_EGSL;
    for (int i = 0; i < 4; i++)
        dz[i] = e[5 * i + 4];
    return SS_OK;
}

!---------------------------------------------------------------------
! stickslip smooth model (6) in the rotating frame, for AUTO-07p.
! U = (p, p', q, q') with p = alpha - Omega_0 t, q = theta - Omega_0 t:
!   J_T p'' = -(kappa_p p' + kappa_i p + u),  u = k (p - q) + beta_v (p' - q')
!   J_B q'' = u - W F(q' + Omega_0),  F(v) = beta (tanh v + A v/(1 + B v^2))
! PAR(1) = beta_v; the others are Table 2 with J_T = 500, kappa_p = 50,
! kappa_i = 750 (the slip-stick case of tests/test_smooth_cycles.c).
!---------------------------------------------------------------------
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
  DOUBLE PRECISION, PARAMETER :: JT=500d0, JB=446d0, K=315d0, W=1d5, &
       OM=13.09d0, KP=50d0, KI=750d0, BETA=1d0/27d0, A=20d0, B=20d0
  DOUBLE PRECISION BV, UT, V, FR
  BV = PAR(1)
  UT = K*(U(1)-U(3)) + BV*(U(2)-U(4))
  V = U(4) + OM
  FR = BETA*(TANH(V) + A*V/(1d0 + B*V*V))
  F(1) = U(2)
  F(2) = -(KP*U(2) + KI*U(1) + UT)/JT
  F(3) = U(4)
  F(4) = (UT - W*FR)/JB
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  DOUBLE PRECISION, PARAMETER :: K=315d0, W=1d5, OM=13.09d0, KI=750d0, &
       BETA=1d0/27d0, A=20d0, B=20d0
  DOUBLE PRECISION UT
  PAR(1) = 100d0
  UT = W*BETA*(TANH(OM) + A*OM/(1d0 + B*OM*OM))
  U(1) = -UT/KI
  U(2) = 0d0
  U(3) = U(1) - UT/K
  U(4) = 0d0
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND
SUBROUTINE ICND
END SUBROUTINE ICND
SUBROUTINE FOPT
END SUBROUTINE FOPT
SUBROUTINE PVLS
END SUBROUTINE PVLS

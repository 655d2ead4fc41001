!---------------------------------------------------------------------
! stickslip smooth model (6) in the rotating frame, for AUTO-07p.
! U = (p, p', q, q') with p = alpha - Omega_0 t, q = theta - Omega_0 t:
!   J_T p'' = -(kappa_p p' + kappa_i p + u),  u = k (p - q) + beta_v (p' - q')
!   J_B q'' = u - W F(q' + Omega_0),  F(v) = beta (tanh v + A v/(1 + B v^2))
! The parameters continued (tests/auto/ss.auto names the branches):
!   PAR(1) = beta_v, PAR(2) = Omega_0, PAR(3) = W / 1e5 (scaled so that
!   AUTO's arclength weighs it like the others), PAR(4) = J_T.
! The rest is Table 2 with kappa_p = 50, kappa_i = 750 (the slip-stick
! case of tests/test_smooth_cycles.c); PAR(11) is AUTO's period.
!---------------------------------------------------------------------
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
  DOUBLE PRECISION, PARAMETER :: JB=446d0, K=315d0, KP=50d0, KI=750d0, &
       BETA=1d0/27d0, A=20d0, B=20d0
  DOUBLE PRECISION BV, OM, W, JT, UT, V, FR, DFR, TH
  BV = PAR(1)
  OM = PAR(2)
  W = PAR(3)*1d5
  JT = PAR(4)
  UT = K*(U(1)-U(3)) + BV*(U(2)-U(4))
  V = U(4) + OM
  FR = BETA*(TANH(V) + A*V/(1d0 + B*V*V))
  F(1) = U(2)
  F(2) = -(KP*U(2) + KI*U(1) + UT)/JT
  F(3) = U(4)
  F(4) = (UT - W*FR)/JB
  IF (IJAC == 0) RETURN
  ! The analytic Jacobian (JAC = 1 in c.ss_*): AUTO's Hopf and fold test
  ! functions and its Floquet multipliers come from it, and differences
  ! would cost them digits.  F'(v) = beta (sech^2 v + A (1 - B v^2) /
  ! (1 + B v^2)^2).
  TH = TANH(V)
  DFR = BETA*(1d0 - TH*TH + A*(1d0 - B*V*V)/(1d0 + B*V*V)**2)
  DFDU(:,:) = 0d0
  DFDU(1,2) = 1d0
  DFDU(2,1) = -(KI + K)/JT
  DFDU(2,2) = -(KP + BV)/JT
  DFDU(2,3) = K/JT
  DFDU(2,4) = BV/JT
  DFDU(3,4) = 1d0
  DFDU(4,1) = K/JB
  DFDU(4,2) = BV/JB
  DFDU(4,3) = -K/JB
  DFDU(4,4) = -(BV + W*DFR)/JB
  IF (IJAC == 1) RETURN
  DFDP(:,1:4) = 0d0
  DFDP(2,1) = -(U(2) - U(4))/JT
  DFDP(4,1) = (U(2) - U(4))/JB
  DFDP(4,2) = -W*DFR/JB
  DFDP(4,3) = -1d5*FR/JB
  DFDP(2,4) = (KP*U(2) + KI*U(1) + UT)/(JT*JT)
END SUBROUTINE FUNC

! The steady rotation (p' = q' = 0) at Table 2's beta_v = 0, Omega_0,
! W and J_T = 500: u = W F(Omega_0) = kappa_i (-p) = k (p - q).  It does
! not depend on beta_v or J_T.
SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  DOUBLE PRECISION, PARAMETER :: K=315d0, KI=750d0, BETA=1d0/27d0, &
       A=20d0, B=20d0
  DOUBLE PRECISION UT, OM, W
  PAR(1) = 0d0
  PAR(2) = 13.09d0
  PAR(3) = 1d0
  PAR(4) = 500d0
  OM = PAR(2)
  W = PAR(3)*1d5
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

"""Property tests of the rotation utilities (hypothesis)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from flexwing.numerics import H
from flexwing.structure.rotations import (
    J_l, J_l_inv, matrix_to_quat, quat_conj, quat_from_rotvec, quat_mul, quat_to_matrix, rotvec_from_quat, skew,
)

vec = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=200, deadline=None)
@given(vec)
def test_exp_is_orthogonal_and_log_inverts_it(psi):
    q = quat_from_rotvec(psi)
    R = quat_to_matrix(q)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0
    if np.linalg.norm(psi) < np.pi - 1e-6:
        assert np.allclose(rotvec_from_quat(q), psi, atol=1e-9)
    assert np.allclose(quat_to_matrix(matrix_to_quat(R)), R, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(vec, vec)
def test_quaternion_product_is_matrix_product(a, b):
    qa, qb = quat_from_rotvec(a), quat_from_rotvec(b)
    assert np.allclose(quat_to_matrix(quat_mul(qa, qb)), quat_to_matrix(qa) @ quat_to_matrix(qb), atol=1e-12)
    assert np.allclose(quat_to_matrix(quat_mul(quat_conj(qa), qa)), np.eye(3), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(vec, vec)
def test_left_jacobian_is_the_derivative_of_exp(psi, dpsi):
    # d exp(psi + h dpsi)/dh = hat(J_l dpsi) exp(psi): checked by complex step
    if np.linalg.norm(psi) > 3.0:
        return
    R = quat_to_matrix(quat_from_rotvec(psi))
    dR = quat_to_matrix(quat_from_rotvec(psi + 1j * H * dpsi)).imag / H
    assert np.allclose(dR, skew(J_l(psi) @ dpsi) @ R, atol=1e-9)
    assert np.allclose(J_l(psi) @ J_l_inv(psi), np.eye(3), atol=1e-9)

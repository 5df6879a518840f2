"""Smoke test of `rehab-robot bench ik --quick`: it runs, and the numerical IK it compares with
converges to the closed-form solution (speed itself is never asserted)."""
from rehab_robot.bench import ik


def test_quick_bench_reports_times_and_dls_agrees_with_the_closed_form():
    result = ik.run(quick=True)
    for key in ('single_solve_us', 'batch_per_pose_us', 'pinocchio_dls_us'):
        assert result[key] > 0.0
    assert result['pinocchio_dls_iterations_max'] < 100          # converged to 1e-9 m every time
    assert result['pinocchio_dls_vs_closed_form_max_rad'] < 1e-6

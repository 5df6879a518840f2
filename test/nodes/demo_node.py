"""A minimal RehabNode for the runtime tests: three typed parameters, one subscription."""
import sys

from rehab_robot.nodes.runtime import ParamSpec, RehabNode, run_node

PARAMS = (
    ParamSpec(name='gain', default=1.0, lo=0.0, hi=10.0, description='[1] a gain'),
    ParamSpec(name='mode', default='passive', choices=('passive', 'active'), description='a mode'),
    ParamSpec(name='fixed', default=3, lo=1, hi=5, read_only=True, description='a read-only count'),
)


class Demo(RehabNode):
    def __init__(self, **kwargs):
        super().__init__('demo', **kwargs)
        p = self.declare_params(PARAMS)
        self.get_logger().info(f'started gain={p["gain"]} mode={p["mode"]} fixed={p["fixed"]}')


if __name__ == '__main__':
    sys.exit(run_node(Demo, executor=sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] != '--ros-args' else 'single'))

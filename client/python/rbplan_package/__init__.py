"""rbplan: the Python client of the rbplan planning service (rbplan.v1).

    import rbplan
    with rbplan.RbplanClient("127.0.0.1:50051") as client:
        session = client.create_session(rbplan.session_config(particles=100, seed=7))

Everything public of the client module (rbplan_client, its name in a checkout
of the repository) is here; the generated messages and stubs are
rbplan.v1.*_pb2 and rbplan.v1.planning_service_pb2_grpc. __version__ is the
project's version, the one rbplan-server reports in GetServerInfo.
"""

from rbplan_client import *  # noqa: F401,F403  (the package's whole API)

from rbplan._version import __version__  # noqa: F401  (written when the package is built)

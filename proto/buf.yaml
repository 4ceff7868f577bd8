# buf lint configuration for the public contract (optional tooling:
# `npx @bufbuild/buf lint proto`). STANDARD rules, with two exceptions that
# resource-oriented design (AIP-131/133) asks for: Create and Get return the
# Session resource itself, not a CreateSessionResponse, and GetBelief returns
# the Belief resource.
version: v1
lint:
  use:
    - STANDARD
  except:
    - RPC_REQUEST_RESPONSE_UNIQUE
    - RPC_RESPONSE_STANDARD_NAME
  rpc_allow_google_protobuf_empty_responses: true
  ignore:
    # Vendored from gRPC, not ours to restyle.
    - grpc

# The bearer tokens the server and the workers share (the server reads client= and worker= lines
# from its --token-file; a worker reads its worker= line). Replace both values before applying, e.g.
#   kubectl create secret generic sowsim-tokens --from-file=tokens=./tokens
# More tokens (read / submit / admin scopes, rotation) are made at run time with
# `sowsim-server token create` or POST /v1/tokens and live hashed in the database, not here.
apiVersion: v1
kind: Secret
metadata:
  name: sowsim-tokens
  labels: { app.kubernetes.io/part-of: sowsim }
type: Opaque
stringData:
  tokens: |
    client=REPLACE-WITH-A-CLIENT-TOKEN
    worker=REPLACE-WITH-A-WORKER-TOKEN

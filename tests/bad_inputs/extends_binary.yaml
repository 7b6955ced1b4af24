extends: binary_garbage.yaml

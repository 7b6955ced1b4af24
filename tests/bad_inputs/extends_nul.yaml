extends: "a\0b.yaml"

extends: /dev/zero

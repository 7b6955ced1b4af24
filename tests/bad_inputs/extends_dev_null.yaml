extends: /dev/null

extends: shadow_like.txt

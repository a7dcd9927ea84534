%YAML:1.0
---gp: 0
s:
   - { a': 0, b: 47,inliers: 3 }

icp: icp.yaml
elevation: elevation.yaml
teach: {node_spacing: 0.5}
drive: {tracker: {max_speed: 0.5}, safety: {front: 1.0}}
envelope: {level: 0.95}

# camera_hand_air.yaml with re-planning off: one plan at the first trusted estimate.
ball: {sensor: camera, release: hand}
air: {enabled: true}
control: {replan: {enabled: false}}

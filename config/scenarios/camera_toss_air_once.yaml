# camera_toss_air.yaml with re-planning off: one plan at the first trusted estimate.
ball: {sensor: camera, release: toss}
air: {enabled: true}
control: {replan: {enabled: false}}

# The framework demo: a talker and a listener on /chatter in one container.
#   build/bin/vantage run config/demo.yaml
#   build/bin/vantage topic echo /chatter        (in a second terminal)
container:
  name: demo_container
  executor: single_threaded
components:
  - class: vantage::demo::Talker
    name: talker
    parameters:
      message: Hello World
      period_s: 1.0
  - class: vantage::demo::Listener
    name: listener

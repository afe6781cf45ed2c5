# Three machines of a building, as docs/deploy.md walks through: the actuator driver (here the
# plant simulator) and the wind model on the roof, the sensor and TDC controller on a control
# PC, the supervisor, dashboard and recorder in the control room. The addresses are those of
# the namespace harness (tests/site/netns.py); put your machines' addresses here.
domain: 12
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind]}
  control: {address: 10.77.0.2, services: [sensor, controller]}
  office:  {address: 10.77.0.3, services: [supervisor, dashboard, recorder]}

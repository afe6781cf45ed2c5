# The namespace tests' site: the loop over three hosts (tests/site/site_test.py).
domain: 37
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind]}
  control: {address: 10.77.0.2, services: [sensor, controller]}
  office:  {address: 10.77.0.3, services: [supervisor]}

# armlab on Kubernetes: a Deployment of `armlab serve` replicas, a Service, an Ingress that passes
# websockets with long timeouts (ingress-nginx), and the class's join code in a Secret.
#   kubectl create secret generic armlab-join --from-literal=code=K7Q2XD
#   kubectl apply -f deploy/k8s/armlab.yaml
# The image is the repository's Dockerfile (docker build -t armlab .), pushed where the cluster pulls.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: armlab
  labels: {app: armlab}
spec:
  replicas: 4                          # about 20–40 students each on 2 cores (README)
  selector:
    matchLabels: {app: armlab}
  template:
    metadata:
      labels: {app: armlab}
    spec:
      terminationGracePeriodSeconds: 60
      containers:
        - name: armlab
          image: armlab:latest
          args: [".venv/bin/armlab", "serve", "--host", "0.0.0.0", "--port", "8080", "--grace", "50"]
          ports:
            - {name: http, containerPort: 8080}
          env:
            - name: ARMLAB_JOIN_CODE
              valueFrom:
                secretKeyRef: {name: armlab-join, key: code}
          readinessProbe:              # 503 while draining: the Service stops sending students
            httpGet: {path: /healthz, port: http}
            periodSeconds: 5
            failureThreshold: 1
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 90
            periodSeconds: 20
          startupProbe:                # the lessons are checked and warmed up before the port opens
            httpGet: {path: /healthz, port: http}
            periodSeconds: 5
            failureThreshold: 60
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {memory: 2Gi}
---
apiVersion: v1
kind: Service
metadata:
  name: armlab
spec:
  selector: {app: armlab}
  ports:
    - {name: http, port: 80, targetPort: http}
---
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: armlab
  annotations:
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"     # websockets: a student thinks a while
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-buffering: "off"
spec:
  ingressClassName: nginx
  rules:
    - host: armlab.example.edu
      http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service: {name: armlab, port: {name: http}}
